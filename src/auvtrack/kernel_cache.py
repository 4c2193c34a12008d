"""Keep numba's on-disk kernel cache coherent with the ``register_jitable`` sources compiled into it.

numba keys a cached ``@njit(cache=True)`` kernel on its *own* source file only, so a kernel in one
module (``simulation/_kernels/loop.py``, ``models/remus100.py``, ...) would keep a stale machine-code copy
of a model or law compiled in from another module after that module changed.  This is the package's one
mechanism against that: :func:`refresh_kernel_cache` fingerprints every kernel source directory
(:data:`KERNEL_SOURCE_DIRS`: ``models``, ``control``, ``simulation``, with their subpackages) and, when
the fingerprint differs from the one stored beside the cache, drops the cached kernels
(``__pycache__/*.nbi|*.nbc``) under those directories so that they are recompiled.  It runs once per process, on import of
``auvtrack.models``, ``auvtrack.control`` and ``auvtrack.simulation._kernels`` (whichever comes first),
i.e. before any kernel is called.  Read-only installs are left alone (numba then keeps its own
per-file invalidation).

The directories are named by path only; nothing here imports a layer (import-linter contract).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

__all__ = ["KERNEL_SOURCE_DIRS", "drop_stale_kernels", "refresh_kernel_cache"]

_PACKAGE = Path(__file__).parent
KERNEL_SOURCE_DIRS: tuple[Path, ...] = (
    _PACKAGE / "models",
    _PACKAGE / "control",
    _PACKAGE / "planning",
    _PACKAGE / "simulation",
)
_STAMP = _PACKAGE / "simulation" / "_kernels" / "__pycache__" / "kernels.sha256"
_refreshed = False


def _fingerprint(source_dirs: Sequence[Path]) -> str:
    digest = hashlib.sha256()
    for d in source_dirs:
        for src in sorted(d.rglob("*.py")):
            digest.update(f"{d.name}/{src.relative_to(d).as_posix()}".encode())
            digest.update(src.read_bytes())
    return digest.hexdigest()


def drop_stale_kernels(source_dirs: Sequence[Path], stamp: Path) -> bool:
    """Delete the cached kernels of ``source_dirs`` when any ``*.py`` in them changed since ``stamp``.

    Returns True when the cache was dropped (first sight or a change), False when it was kept or the
    cache is not writable.
    """
    try:
        fingerprint = _fingerprint(source_dirs)
        if stamp.exists() and stamp.read_text() == fingerprint:
            return False
        for d in source_dirs:
            for f in [*d.rglob("__pycache__/*.nbi"), *d.rglob("__pycache__/*.nbc")]:
                f.unlink(missing_ok=True)
        stamp.parent.mkdir(parents=True, exist_ok=True)
        tmp = stamp.with_suffix(".tmp")
        tmp.write_text(fingerprint)
        tmp.replace(stamp)
    except OSError:
        return False  # read-only install: numba then keeps its own per-file invalidation
    return True


def refresh_kernel_cache() -> None:
    """Run :func:`drop_stale_kernels` on the package's kernel sources, once per process."""
    global _refreshed
    if not _refreshed:
        _refreshed = True
        drop_stale_kernels(KERNEL_SOURCE_DIRS, _STAMP)

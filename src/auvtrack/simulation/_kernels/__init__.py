"""All numba kernels of auvtrack (``@njit(cache=True)``, no fastmath), one module per family.

Each kernel has a pure-numpy twin elsewhere (models/, control/) selected with
``backend="numpy"``; tests check the two agree to 1e-12.

Cache coherence: numba keys a cached kernel on its *own* source file only, so a kernel in
``loop.py`` would keep a stale copy of a model or law compiled in from ``models/`` or
``control/`` (``register_jitable`` sources) after that file changed.  On import this package
therefore fingerprints every kernel source (``simulation/_kernels``, ``models``, ``control``) and,
when the fingerprint differs from the one stored beside the cache, drops the cached kernels
(``__pycache__/*.nbi|*.nbc`` of those packages) so that they are recompiled.  Read-only installs
are left alone.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__: list[str] = []


def _kernel_source_dirs() -> list[Path]:
    here = Path(__file__).parent
    package = here.parent.parent
    return [here, package / "models", package / "control"]


def _refresh_cache() -> None:
    here = Path(__file__).parent
    dirs = _kernel_source_dirs()
    digest = hashlib.sha256()
    for d in dirs:
        for src in sorted(d.glob("*.py")):
            digest.update(f"{d.name}/{src.name}".encode())
            digest.update(src.read_bytes())
    cache = here / "__pycache__"
    stamp = cache / "kernels.sha256"
    fingerprint = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == fingerprint:
            return
        for d in dirs:
            pyc = d / "__pycache__"
            if pyc.is_dir():
                for f in list(pyc.glob("*.nbi")) + list(pyc.glob("*.nbc")):
                    f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        tmp = stamp.with_suffix(".tmp")
        tmp.write_text(fingerprint)
        tmp.replace(stamp)
    except OSError:
        pass  # read-only install: numba then keeps its own per-file invalidation


_refresh_cache()

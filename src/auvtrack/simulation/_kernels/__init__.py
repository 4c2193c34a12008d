"""All numba kernels of auvtrack (``@njit(cache=True)``, no fastmath), one module per family.

Each kernel has a pure-numpy twin elsewhere (models/, control/) selected with
``backend="numpy"``; tests check the two agree to 1e-12.

Cache coherence: numba keys a cached kernel on its *own* source file only, so a kernel in
``loop.py`` would keep a stale copy of a controller compiled from ``backstepping.py`` after that
file changed.  On import this package therefore fingerprints all its kernel sources and, when
the fingerprint differs from the one stored beside the cache, drops the cached kernels
(``__pycache__/*.nbi|*.nbc``) so that they are recompiled.  Read-only installs are left alone.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__: list[str] = []


def _refresh_cache() -> None:
    here = Path(__file__).parent
    digest = hashlib.sha256()
    # the control laws' single-source kernels are compiled into loops here: fingerprint them too
    for src in sorted(here.glob("*.py")) + sorted((here.parent.parent / "control").glob("*_kernel.py")):
        digest.update(src.name.encode())
        digest.update(src.read_bytes())
    cache = here / "__pycache__"
    stamp = cache / "kernels.sha256"
    fingerprint = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == fingerprint:
            return
        if cache.is_dir():
            for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
                f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        tmp = stamp.with_suffix(".tmp")
        tmp.write_text(fingerprint)
        tmp.replace(stamp)
    except OSError:
        pass  # read-only install: numba then keeps its own per-file invalidation


_refresh_cache()

"""Keep numba's on-disk cache of a kernel module coherent with the helpers it inlines.

numba keys a cached ``@njit(cache=True)`` function on its *own* source file only, so a kernel that
calls ``register_jitable`` helpers from another module would keep a stale machine-code copy after
that module changed. :func:`drop_stale_cache` fingerprints the kernel module and its dependencies
and, when the fingerprint changed, deletes that module's cached kernels so they are recompiled.
Read-only installs are left alone (numba then falls back to its own per-file invalidation).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

__all__ = ["drop_stale_cache"]


def drop_stale_cache(module_file: str, dependencies: Sequence[str]) -> None:
    """Delete ``__pycache__/<module>.*.nbi|nbc`` when ``module_file`` or a dependency changed."""
    here = Path(module_file)
    digest = hashlib.sha256()
    for src in [here, *(Path(d) for d in dependencies)]:
        digest.update(src.name.encode())
        try:
            digest.update(src.read_bytes())
        except OSError:
            return
    cache = here.parent / "__pycache__"
    stamp = cache / f"{here.stem}.numba-deps.sha256"
    fingerprint = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == fingerprint:
            return
        if cache.is_dir():
            for f in [*cache.glob(f"{here.stem}.*.nbi"), *cache.glob(f"{here.stem}.*.nbc")]:
                f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        tmp = stamp.with_suffix(".tmp")
        tmp.write_text(fingerprint)
        tmp.replace(stamp)
    except OSError:
        pass

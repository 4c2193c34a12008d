"""All loop kernels of auvtrack (``@njit(cache=True)``, no fastmath), one module per family.

The models and laws they compile in are ``register_jitable`` functions in ``models/`` and
``control/``.  Cache coherence (a kernel here keeps a stale copy of a model or law after that file
changed) is handled by the package's one mechanism, :func:`auvtrack.kernel_cache.refresh_kernel_cache`,
run on import.
"""

from __future__ import annotations

from ...kernel_cache import refresh_kernel_cache

__all__: list[str] = []

refresh_kernel_cache()

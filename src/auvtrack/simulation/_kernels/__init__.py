"""All numba kernels of auvtrack (``@njit(cache=True)``, no fastmath), one module per family.

Each kernel has a pure-numpy twin elsewhere (models/, control/) selected with
``backend="numpy"``; tests check the two agree to 1e-12.
"""

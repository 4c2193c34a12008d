"""The timed curves' position and its three time derivatives as numba-compilable functions (issue #12 item 6).

One source per curve kind: ``helix_at`` and ``sinusoid_at`` are plain Python functions marked
``register_jitable``; ``Helix.derivatives`` and ``Sinusoid.derivatives`` (``planning._curves``) fill their
(4, N, 3) arrays with the compiled loops below, and the tests run the same functions uncompiled (on floats,
and on complex times for the complex-step check of the analytic derivatives).  Generic in t: float or
complex.  Parameters arrive as NamedTuples of floats, built from the curve dataclasses by field name.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numba.extending import register_jitable

__all__ = ["HelixKernel", "SinusoidKernel", "helix_at", "sinusoid_at", "fill_helix", "fill_sinusoid"]


class HelixKernel(NamedTuple):
    """``Helix`` for the kernels: the phase rate carries the turn sense (sigma w)."""

    radius_m: float
    rate_rad_s: float
    z_rate_m_s: float
    start_phase_rad: float
    x_m: float
    y_m: float
    z_m: float


class SinusoidKernel(NamedTuple):
    """``Sinusoid`` for the kernels: start point, axis and normal unit vectors, w = 2 pi / T_p."""

    x_m: float
    y_m: float
    z_m: float
    axial_speed_m_s: float
    ax: float
    ay: float
    az: float
    nx: float
    ny: float
    nz: float
    amplitude_m: float
    omega_rad_s: float
    phase_rad: float


@register_jitable
def helix_at(C: HelixKernel, t: Any) -> Any:
    """Helix (56a-c) and its time derivatives at t: (position, velocity, acceleration, jerk), each (x, y, z) NED.

    x = x_c + a cos(ph), y = y_c + a sin(ph), z = z_c + zdot t, ph = phi0 + sigma w t.
    """
    a, w = C.radius_m, C.rate_rad_s
    ph = C.start_phase_rad + w * t
    c, s = np.cos(ph), np.sin(ph)
    zero = 0.0 * t
    return (
        (C.x_m + a * c, C.y_m + a * s, C.z_m + C.z_rate_m_s * t),
        (-a * w * s, a * w * c, C.z_rate_m_s + zero),
        (-a * w * w * c, -a * w * w * s, zero),
        (a * w**3 * s, -a * w**3 * c, zero),
    )


@register_jitable
def sinusoid_at(C: SinusoidKernel, t: Any) -> Any:
    """Weave c(t) = c0 + U_a t e_a + A sin(w t + phase) e_n and its time derivatives at t (``Sinusoid``)."""
    w, A = C.omega_rad_s, C.amplitude_m
    ph = w * t + C.phase_rad
    s, c = np.sin(ph), np.cos(ph)
    ut = C.axial_speed_m_s * t
    k0, k1, k2, k3 = A * s, A * w * c, -A * w * w * s, -A * w**3 * c
    U = C.axial_speed_m_s
    return (
        (C.x_m + ut * C.ax + k0 * C.nx, C.y_m + ut * C.ay + k0 * C.ny, C.z_m + ut * C.az + k0 * C.nz),
        (U * C.ax + k1 * C.nx, U * C.ay + k1 * C.ny, U * C.az + k1 * C.nz),
        (k2 * C.nx, k2 * C.ny, k2 * C.nz),
        (k3 * C.nx, k3 * C.ny, k3 * C.nz),
    )


@register_jitable
def _store(out: Any, k: int, d: Any) -> None:
    for c in range(3):
        out[0, k, c] = d[0][c]
        out[1, k, c] = d[1][c]
        out[2, k, c] = d[2][c]
        out[3, k, c] = d[3][c]


@njit(cache=True)
def _fill_helix(C: HelixKernel, t: Any, out: Any) -> None:  # pragma: no cover - compiled
    for k in range(t.shape[0]):
        _store(out, k, helix_at(C, t[k]))


@njit(cache=True)
def _fill_sinusoid(C: SinusoidKernel, t: Any, out: Any) -> None:  # pragma: no cover - compiled
    for k in range(t.shape[0]):
        _store(out, k, sinusoid_at(C, t[k]))


def _filled(fill: Any, C: Any, t: Any) -> np.ndarray:
    tt = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=np.float64)))
    out = np.empty((4, tt.size, 3))
    fill(C, tt, out)
    return out


def fill_helix(C: HelixKernel, t: Any) -> np.ndarray:
    """(4, N, 3) position, velocity, acceleration, jerk of the helix at the times t (N,), compiled."""
    return _filled(_fill_helix, C, t)


def fill_sinusoid(C: SinusoidKernel, t: Any) -> np.ndarray:
    """(4, N, 3) position, velocity, acceleration, jerk of the weave at the times t (N,), compiled."""
    return _filled(_fill_sinusoid, C, t)

"""Lyapunov function of ``auvtrack.analysis.lyapunov_local`` along a simulated run (co-moving errors,
monotonicity, entry into the estimated sublevel set).  Pure computation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..models.kinematics import wrap_angle

if TYPE_CHECKING:
    from .lyapunov_local import LocalLyapunov

__all__ = ["RunLyapunov", "comoving_errors", "lyapunov_along_run"]


def comoving_errors(t, X, R) -> np.ndarray:
    """Errors x - x_R in the reference's co-moving frame, (N, 12).

    The NED position error is rotated back about NED z by the reference's turn angle
    psi_R(t) - psi_R(t[0]) (the screw motion g_t of ``auvtrack.analysis.linearize``); Euler-angle
    errors are wrapped to (-pi, pi]; velocities and rates are body-frame and unchanged.
    """
    X = np.asarray(X, dtype=float)[:, :12]
    R = np.asarray(R, dtype=float)[:, :12]
    E = X - R
    a = np.unwrap(R[:, 11]) - R[0, 11]
    ca, sa = np.cos(a), np.sin(a)
    ex, ey = E[:, 6].copy(), E[:, 7].copy()
    E[:, 6] = ca * ex + sa * ey
    E[:, 7] = -sa * ex + ca * ey
    E[:, 9:12] = -wrap_angle(-E[:, 9:12])
    return E


@dataclass(frozen=True)
class RunLyapunov:
    """V along a simulated run (measured, not proven).

    Attributes
    ----------
    t, V : (N,) arrays
        Time [s] and V(e(t) - offset), e the co-moving error (``comoving_errors()``); non-finite
        samples (a run that stopped) are dropped.
    V_initial, V_final : float
    monotone_from_s : float
        Earliest sample time from which V never rises to the end of the run, a rise being
        V[k+1] - V[k] > rtol V[k] + atol V_initial (round-off at the floor is not a rise); nan if V
        rises at the last step.
    n_rises : int
        Rises (same definition) before ``monotone_from_s``.
    enters_set_s : float
        First time with V <= c (nan if never).
    stays_in_set : bool
        V <= c from ``enters_set_s`` to the end.
    """

    t: np.ndarray
    V: np.ndarray
    V_initial: float
    V_final: float
    monotone_from_s: float
    n_rises: int
    enters_set_s: float
    stays_in_set: bool


def lyapunov_along_run(
    lf: LocalLyapunov, t, X, R, *, c: float, offset=None, rtol: float = 1e-9, atol: float = 1e-12
) -> RunLyapunov:
    """Evaluate V on a run; when does it become monotone, when does it enter {V <= c}.

    Parameters
    ----------
    lf : LocalLyapunov
    t : (N,) array [s]; X, R : (N, >=12) arrays
        Simulated state and reference (``STATE_LABELS`` order).
    c : float
        Level of the estimated set (``RegionEstimate.c``).
    offset : (12,) array, optional
        Steady error subtracted from the co-moving error (default none: errors relative to the run's
        reference; V then tends to the floor left by the steady tracking offset).
    rtol, atol : float
        Rise tolerance, see ``RunLyapunov.monotone_from_s``.

    Returns
    -------
    RunLyapunov
    """
    t = np.asarray(t, dtype=float)
    E = comoving_errors(t, X, R)
    if offset is not None:
        E = E - np.asarray(offset, dtype=float)
    ok = np.all(np.isfinite(E), axis=1)
    t, E = t[ok], E[ok]
    V = lf.values(E)
    rise = np.nonzero(np.diff(V) > rtol * V[:-1] + atol * V[0])[0]
    if rise.size == 0:
        mono, n_rises = float(t[0]), 0
    else:
        k = int(rise[-1]) + 1
        mono, n_rises = (float(t[k]) if k < len(t) - 1 else math.nan), int(rise.size)
    inside = V <= c
    enter = np.nonzero(inside)[0]
    enters = float(t[enter[0]]) if enter.size else math.nan
    stays = bool(enter.size and np.all(inside[enter[0] :]))
    return RunLyapunov(t, V, float(V[0]), float(V[-1]), mono, n_rises, enters, stays)

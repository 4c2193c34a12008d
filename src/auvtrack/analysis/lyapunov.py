"""Check of the ultimate bound (53)-(55) on the logged V3 of (45).

The paper states V3(t) <= V3(0) exp(-2 xi t) + c_o / (2 xi) (54) for some xi > 0 and a small
c_o >= 0 but gives neither constant.  Any bounded V3 satisfies (54) with a large c_o, so the check
is made with the *observed* ultimate bound B = max V3 over the last ``tail_fraction`` of the run
(B stands for c_o / (2 xi)) and asks for the largest rate xi* with V3(t) <= V3(0) e^{-2 xi* t} + B
for all t.  The bound is "observed" when the run ended normally, V3 stayed finite, the ultimate
bound is below the initial value (B < V3(0): there was decay at all) and xi* > 0, i.e. V3 never
rose above V3(0) + B.  This is a necessary check of (54), not a proof.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["LyapunovCheck", "check_lyapunov_bound"]


@dataclass(frozen=True)
class LyapunovCheck:
    """Result of ``check_lyapunov_bound()`` (all floats; JSON-ready via ``as_dict()``)."""

    V3_initial: float
    V3_final: float
    V3_max: float
    ultimate_bound: float
    xi_estimate: float
    bound_observed: bool
    max_increase_ratio: float

    def as_dict(self) -> dict:
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()}


def check_lyapunov_bound(t, V3, *, tail_fraction: float = 0.2, completed: bool = True) -> LyapunovCheck:
    """Test the logged V3 (45) against (54) with the observed ultimate bound.

    Parameters
    ----------
    t, V3 : (N,) arrays [s], [-]
    tail_fraction : float
        Part of the run (at its end) whose maximum defines the ultimate bound B.
    completed : bool
        False when the run stopped early (the bound is then not observed).

    Returns
    -------
    LyapunovCheck (xi_estimate [1/s] is +inf when V3 <= B throughout).
    """
    t = np.asarray(t, dtype=float)
    V = np.asarray(V3, dtype=float)
    ok = np.isfinite(V)
    if V.size == 0 or not ok[0]:
        return LyapunovCheck(math.nan, math.nan, math.nan, math.nan, math.nan, False, math.nan)
    t = t[ok]
    V = V[ok]
    V0 = float(V[0])
    tail = t >= t[-1] - tail_fraction * (t[-1] - t[0])
    B = float(V[tail].max())
    excess = V - B
    mask = (excess > 0) & (t > t[0])
    if not mask.any():
        xi = math.inf
    elif V0 <= 0 or np.any(excess[mask] >= V0):
        xi = -math.inf if V0 <= 0 else float(np.min(-np.log(excess[mask] / V0) / (2 * (t[mask] - t[0]))))
    else:
        xi = float(np.min(-np.log(excess[mask] / V0) / (2 * (t[mask] - t[0]))))
    observed = bool(completed and np.all(ok) and B < V0 and xi > 0)
    return LyapunovCheck(V0, float(V[-1]), float(V.max()), B, xi, observed, float(V.max() / V0) if V0 > 0 else math.inf)

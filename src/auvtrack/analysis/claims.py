"""The quantitative claims of Sec. IV, each computed from a run's time series.

Every claim is one sentence of Sec. IV turned into a measurable rule (stated in ``rule``):

* times "after / in about / need X s" hold when the measured settling time is <= 1.2 X;
* "of the order of X" holds when the measured steady magnitude is <= 2 X;
* a run that did not finish (status other than ``ok``) holds no claim.

Settling uses ``auvtrack.analysis.metrics.settling_time()`` with the band given per claim:
2 % of the signal's peak excursion, floored by an absolute tolerance (velocities 1e-4 m/s, rates
1e-5 rad/s, fins 0.1 deg); position and Euler-angle convergence use the paper's own numbers as band
(5 mm; 0.3 deg steady value +/- 0.05 deg).
"""

from __future__ import annotations

import math

import numpy as np

from .metrics import saturation_fraction, settling_time, steady_value

__all__ = ["CLAIM_IDS", "compute_claims", "signal_settling"]

CLAIM_IDS = (
    "low_control_effort",
    "stern_bow_settle_5s",
    "rudder_limit_then_converges",
    "u_e_10s",
    "v_e_w_e_20s",
    "angular_velocity_errors_20s",
    "position_errors_15s",
    "position_error_5mm",
    "euler_errors_15s",
    "euler_error_0p3deg",
)

_ABOUT = 1.2
_ORDER = 2.0


def signal_settling(t, y, *, abs_tol: float, rel: float = 0.02, target=0.0) -> float:
    """Settling time of ``y`` to ``target`` (None: its steady value) within max(abs_tol, rel * peak excursion)."""
    y = np.asarray(y, dtype=float)
    if not np.all(np.isfinite(y)):
        return math.inf
    c = steady_value(t, y) if target is None else target
    band = max(abs_tol, rel * float(np.max(np.abs(y - c))))
    return settling_time(t, y, band=band, target=c)


def _fmt(v, unit, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "never" if v == math.inf else "n/a"
    return f"{v:.{digits}g} {unit}"


def compute_claims(ts, *, fin_limit_rad: float, status: str = "ok") -> list[dict]:
    """Claims table of one run.

    Parameters
    ----------
    ts : mapping of column name -> (N,) array
        The ``timeseries.csv`` columns (``t``, states, ``*_ref``, ``T``, ``delta_*``, ``delta_*_cmd``, ``V3``).
    fin_limit_rad : float
    status : str
        Run status; anything but ``"ok"`` makes every claim fail.

    Returns
    -------
    list of dict with keys ``id, claim, paper, measured, value, rule, holds, verdict``.  The rules
    are one-sided (a measured time or size at most 1.2 x / 2 x the paper's); ``verdict`` says
    ``"better than claimed"`` when a claim holds with a measured value below half the paper's
    number, ``"holds"`` otherwise when it holds, ``"does not hold"`` when it does not.
    """
    t = np.asarray(ts["t"], dtype=float)
    done = status == "ok"
    e = {
        k: np.asarray(ts[k], dtype=float) - np.asarray(ts[k + "_ref"], dtype=float)
        for k in ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
    }
    for k in ("phi", "theta", "psi"):
        e[k] = (e[k] + math.pi) % (2 * math.pi) - math.pi
    table = _ClaimTable(done)
    _effort_claims(table.add, ts, t, fin_limit_rad)
    _velocity_claims(table.add, t, e)
    _pose_claims(table.add, t, e, done)
    return table.rows


class _ClaimTable:
    """Rows of the claims table; ``add`` appends one (every claim fails unless the run completed)."""

    def __init__(self, done: bool) -> None:
        self.done = done
        self.rows: list[dict] = []

    def add(self, cid, claim, paper, value, unit, rule, holds, measured=None, paper_value=None) -> None:
        done = self.done
        out = self.rows
        ok = bool(done and holds)
        better = (
            ok and paper_value is not None and value is not None and math.isfinite(value) and value < 0.5 * paper_value
        )
        out.append(
            dict(
                id=cid,
                claim=claim,
                paper=paper,
                measured=measured if measured is not None else _fmt(value, unit),
                value=None if value is None or not math.isfinite(value) else float(value),
                rule=rule,
                holds=ok,
                verdict="better than claimed" if better else ("holds" if ok else "does not hold"),
            )
        )


def _effort_claims(add, ts, t, fin_limit_rad: float) -> None:
    """Control effort and fin claims (Sec. IV, Fig. 3(f))."""
    lim = fin_limit_rad
    rud_frac = saturation_fraction(ts["delta_r_cmd"], lim)
    st_frac = saturation_fraction(ts["delta_s_cmd"], lim)
    T = np.asarray(ts["T"], dtype=float)
    T_ss = steady_value(t, T)
    T_peak_ratio = float(np.nanmax(np.abs(T)) / abs(T_ss)) if np.isfinite(T_ss) and T_ss != 0 else math.inf
    add(
        "low_control_effort",
        "low control effort",
        "qualitative (Sec. IV)",
        rud_frac,
        "",
        "stern never saturated, rudder saturated < 5 % of the samples, peak |T| <= 20 x its steady value",
        st_frac == 0.0 and rud_frac < 0.05 and T_peak_ratio <= 20.0,
        measured=f"rudder saturated {100 * rud_frac:.3g} % of samples, stern {100 * st_frac:.3g} %, "
        f"peak |T| = {np.nanmax(np.abs(T)):.4g} N = {T_peak_ratio:.3g} x steady T ({T_ss:.4g} N)",
    )
    ts_s = signal_settling(t, ts["delta_s"], abs_tol=math.radians(0.1), target=None)
    ts_b = signal_settling(t, ts["delta_b"], abs_tol=math.radians(0.1), target=None)
    v = max(ts_s, ts_b)
    add(
        "stern_bow_settle_5s",
        "stern and bow planes converge to their steady values",
        "after 5 s",
        v,
        "s",
        f"settling time to the steady value (band 2 % of excursion, >= 0.1 deg) <= {_ABOUT} x 5 s",
        v <= _ABOUT * 5.0,
        paper_value=5.0,
    )
    cmd_r = np.asarray(ts["delta_r_cmd"], dtype=float)
    hit = np.nonzero(np.abs(cmd_r) > lim)[0]
    ts_r = signal_settling(t, ts["delta_r"], abs_tol=math.radians(0.1), target=None)
    reached = hit.size > 0
    converges = reached and math.isfinite(ts_r) and ts_r < t[-1] - 0.5 * (t[-1] - t[0])
    add(
        "rudder_limit_then_converges",
        "the rudder reaches its limit, then converges",
        "Fig. 3(f): limit reached, then converges",
        ts_r,
        "s",
        "rudder command exceeds the fin limit at some sample and the applied rudder settles "
        "(band 2 % of excursion, >= 0.1 deg) in the first half of the run",
        converges,
        measured=(
            f"limit reached at t = {t[hit[0]]:.3g} s, settles at {_fmt(ts_r, 's')}"
            if reached
            else f"limit never reached; settles at {_fmt(ts_r, 's')}"
        ),
    )


def _velocity_claims(add, t, e) -> None:
    """Convergence of the velocity errors (Sec. IV)."""
    v = signal_settling(t, e["u"], abs_tol=1e-4)
    add(
        "u_e_10s",
        "u_e converges",
        "about 10 s",
        v,
        "s",
        f"settling time of u_e to 0 (band 2 % of peak, >= 1e-4 m/s) <= {_ABOUT} x 10 s",
        v <= _ABOUT * 10,
        paper_value=10.0,
    )
    v = max(signal_settling(t, e["v"], abs_tol=1e-4), signal_settling(t, e["w"], abs_tol=1e-4))
    add(
        "v_e_w_e_20s",
        "v_e and w_e converge",
        "20 s",
        v,
        "s",
        f"max settling time of v_e, w_e to 0 (band 2 % of peak, >= 1e-4 m/s) <= {_ABOUT} x 20 s",
        v <= _ABOUT * 20,
        paper_value=20.0,
    )
    v = max(signal_settling(t, e[k], abs_tol=1e-5) for k in ("p", "q", "r"))
    add(
        "angular_velocity_errors_20s",
        "angular velocity errors converge to zero",
        "after 20 s",
        v,
        "s",
        f"max settling time of p_e, q_e, r_e to 0 (band 2 % of peak, >= 1e-5 rad/s) <= {_ABOUT} x 20 s",
        v <= _ABOUT * 20,
        paper_value=20.0,
    )


def _pose_claims(add, t, e, done: bool) -> None:
    """Convergence and steady size of the position and Euler-angle errors (Sec. IV)."""
    v = max(settling_time(t, e[k], band=5e-3) for k in ("x", "y", "z"))
    add(
        "position_errors_15s",
        "position errors converge into a small neighbourhood",
        "about 15 s",
        v,
        "s",
        f"max settling time of x_e, y_e, z_e into +/- 5 mm <= {_ABOUT} x 15 s",
        v <= _ABOUT * 15,
        paper_value=15.0,
    )
    tail = t >= t[-1] - 0.2 * (t[-1] - t[0])
    pos_ss = float(max(np.nanmax(np.abs(e[k][tail])) for k in ("x", "y", "z"))) if done else math.nan
    add(
        "position_error_5mm",
        "steady position errors",
        "of the order of 5 mm",
        1e3 * pos_ss,
        "mm",
        f"max |x_e|, |y_e|, |z_e| over the last 20 % of the run <= {_ORDER} x 5 mm",
        pos_ss <= _ORDER * 5e-3,
        paper_value=5.0,
    )
    v = max(signal_settling(t, e[k], abs_tol=math.radians(0.05), rel=0.0, target=None) for k in ("phi", "theta", "psi"))
    add(
        "euler_errors_15s",
        "Euler-angle errors converge to their steady values",
        "about 15 s",
        v,
        "s",
        f"max settling time of phi_e, theta_e, psi_e to their steady values (+/- 0.05 deg) <= {_ABOUT} x 15 s",
        v <= _ABOUT * 15,
        paper_value=15.0,
    )
    eul_ss = float(max(abs(steady_value(t, e[k])) for k in ("phi", "theta", "psi"))) if done else math.nan
    add(
        "euler_error_0p3deg",
        "steady Euler-angle errors",
        "of the order of 0.3 deg",
        math.degrees(eul_ss),
        "deg",
        f"max |steady value| of phi_e, theta_e, psi_e <= {_ORDER} x 0.3 deg",
        eul_ss <= math.radians(_ORDER * 0.3),
        paper_value=0.3,
    )

"""Baseline controller: decoupled PID heading, pitch (depth) and surge autopilots with
lookahead-based line-of-sight guidance along the reference curve.

This is the kind of autopilot used by MSS (``remus100.m``) and PythonVehicleSimulator
(``depthHeadingAutopilot``), designed after T. I. Fossen, *Handbook of Marine Craft Hydrodynamics
and Motion Control*, 2nd ed., Wiley 2021 (LOS guidance; PID pole placement
Kp = m w_n^2 - k, Kd = 2 zeta w_n m - d, Ki = (w_n/10) Kp).  Nothing is copied from those
projects; the equations are in ``auvtrack.simulation._kernels.pid_los``, and this module is
their pure-numpy twin (``pid_los_law()``, tests: 1e-12) plus the frozen
``PidLosController`` whose gains come from ``control/data/pid_los_gains.toml``.

Why this baseline: it is what practitioners fly on torpedo AUVs, it uses the same reference
(position, attitude, speed and their rates) as the backstepping law, and it needs only the
controller's own model for gain scheduling, so the campaign's parameter errors affect both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..models.paper import PaperParams, paper_params
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from ..config import TableReader, read_toml

__all__ = ["PidLosGains", "load_pid_los_gains", "pack_pid_los_gains", "pid_los_law", "PidLosController",
           "CONTROLLER_KIND_PID_LOS"]

CONTROLLER_KIND_PID_LOS = 1
"""Kernel kind (``simulation._kernels.loop.CONTROLLER_PID_LOS``)."""

_N_STATES = 5


@dataclass(frozen=True, slots=True, kw_only=True)
class PidLosGains:
    """Gains of the PID/LOS baseline (see the TOML file for the meaning and the sources).

    Lengths in m, rates in rad/s, angles in deg at this boundary (``_deg`` names).
    """

    lookahead_horizontal_m: float = 15.0
    lookahead_vertical_m: float = 10.0
    ki_los_horizontal: float = 0.02
    ki_los_vertical: float = 0.02
    los_integral_limit_m: float = 50.0
    k_along: float = 0.1
    along_limit_m: float = 5.0
    theta_max_deg: float = 30.0
    omega_heading_rad_s: float = 0.3
    zeta_heading: float = 0.9
    ki_ratio_heading: float = 0.1
    omega_pitch_rad_s: float = 0.5
    zeta_pitch: float = 0.9
    ki_ratio_pitch: float = 0.1
    attitude_integral_limit_deg_s: float = 20.0
    k_surge: float = 0.5
    ki_surge: float = 0.05
    surge_integral_limit_m: float = 5.0
    min_surge_m_s: float = 0.2
    source: str = ""

    def __post_init__(self):
        for name in ("lookahead_horizontal_m", "lookahead_vertical_m", "omega_heading_rad_s", "zeta_heading",
                     "omega_pitch_rad_s", "zeta_pitch", "min_surge_m_s", "theta_max_deg"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"PID/LOS gain {name} must be a finite number > 0, got {v!r}")
        for name in ("ki_los_horizontal", "ki_los_vertical", "los_integral_limit_m", "k_along", "along_limit_m",
                     "ki_ratio_heading", "ki_ratio_pitch", "attitude_integral_limit_deg_s", "k_surge", "ki_surge",
                     "surge_integral_limit_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"PID/LOS gain {name} must be a finite number >= 0, got {v!r}")
        if self.theta_max_deg >= 85.0:
            raise ConfigError(f"theta_max_deg must be < 85 deg (Euler kinematics), got {self.theta_max_deg!r}")


def pack_pid_los_gains(g: PidLosGains) -> np.ndarray:
    """Flat read-only float64 vector in the kernel's ``PID_GAIN_LABELS`` layout."""
    a = np.array([
        g.lookahead_horizontal_m, g.lookahead_vertical_m, g.ki_los_horizontal, g.ki_los_vertical,
        g.los_integral_limit_m,
        g.omega_heading_rad_s, g.zeta_heading, g.ki_ratio_heading,
        g.omega_pitch_rad_s, g.zeta_pitch, g.ki_ratio_pitch,
        math.radians(g.attitude_integral_limit_deg_s),
        g.k_surge, g.ki_surge, g.k_along, g.along_limit_m, g.surge_integral_limit_m,
        math.radians(g.theta_max_deg), g.min_surge_m_s,
    ], dtype=np.float64)
    a.flags.writeable = False
    return a


def load_pid_los_gains(path: str | Path | None = None) -> PidLosGains:
    """Read a PID/LOS gains TOML file (default ``control/data/pid_los_gains.toml``); strict."""
    if path is None:
        ref = resources.files("auvtrack.control.data").joinpath("pid_los_gains.toml")
        with resources.as_file(ref) as p:
            data, where = read_toml(p), "pid_los_gains.toml"
    else:
        data, where = read_toml(path), str(path)
    top = TableReader(data, where)
    sources = []
    tg = top.table("guidance")
    vals = dict(
        lookahead_horizontal_m=tg.float("lookahead_horizontal_m", positive=True, unit="m"),
        lookahead_vertical_m=tg.float("lookahead_vertical_m", positive=True, unit="m"),
        ki_los_horizontal=tg.float("ki_los_horizontal", nonnegative=True),
        ki_los_vertical=tg.float("ki_los_vertical", nonnegative=True),
        los_integral_limit_m=tg.float("los_integral_limit_m", nonnegative=True),
        k_along=tg.float("k_along", nonnegative=True),
        along_limit_m=tg.float("along_limit_m", nonnegative=True),
        theta_max_deg=tg.float("theta_max_deg", positive=True, hi=85.0, unit="deg"),
    )
    sources.append(tg.str("source", ""))
    tg.finish()
    for axis in ("heading", "pitch"):
        t = top.table(axis)
        vals[f"omega_{axis}_rad_s"] = t.float("omega_rad_s", positive=True, unit="rad/s")
        vals[f"zeta_{axis}"] = t.float("zeta", positive=True)
        vals[f"ki_ratio_{axis}"] = t.float("ki_ratio", nonnegative=True)
        if axis == "pitch":
            vals["attitude_integral_limit_deg_s"] = t.float("attitude_integral_limit_deg_s", nonnegative=True)
        sources.append(t.str("source", ""))
        t.finish()
    ts = top.table("surge")
    vals.update(k_surge=ts.float("k_surge", nonnegative=True), ki_surge=ts.float("ki_surge", nonnegative=True),
                surge_integral_limit_m=ts.float("surge_integral_limit_m", nonnegative=True),
                min_surge_m_s=ts.float("min_surge_m_s", positive=True, unit="m/s"))
    sources.append(ts.str("source", ""))
    ts.finish()
    top.finish()
    return PidLosGains(**vals, source="; ".join(s for s in sources if s))


def _wrap(a: float) -> float:
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


def _clip(a: float, lim: float) -> float:
    return min(max(a, -lim), lim)


def pid_los_law(x, ref, ref_dot, cparams, gains, cstate, dt):
    """Numpy twin of ``pid_los_control`` (same equations, same order of operations).

    Parameters
    ----------
    x, ref, ref_dot : (12,) array
    cparams : PaperParams  the controller's own model
    gains : (N_PID_GAINS,) array       ``pack_pid_los_gains()`` layout
    cstate : (5,) array                integrator states (not modified)
    dt : float [s]

    Returns
    -------
    tau : (4,) ndarray  unsaturated [T, delta_r, delta_s, delta_b] [N, rad, rad, rad]
    new_cstate : (5,) ndarray  integrator states after this step
    """
    P = cparams
    g = np.asarray(gains, dtype=float)
    c = np.asarray(cstate, dtype=float)
    (DH, DV, KIH, KIV, LOSLIM, WPSI, ZPSI, KIPSI, WTH, ZTH, KITH, ATTLIM,
     KU, KIU, KS, SLIM, ULIM, THMAX, UMIN) = g
    u = float(x[0])
    # guidance: LOS in the horizontal and vertical planes of the path frame at p_R
    xd, yd, zd = ref_dot[6], ref_dot[7], ref_dot[8]
    pi_h = math.atan2(yd, xd)
    gamma = math.atan2(-zd, math.sqrt(xd * xd + yd * yd))
    dx, dy, dz = x[6] - ref[6], x[7] - ref[7], x[8] - ref[8]
    ch, sh = math.cos(pi_h), math.sin(pi_h)
    s_h = dx * ch + dy * sh
    e_h = -dx * sh + dy * ch
    cg, sg = math.cos(gamma), math.sin(gamma)
    e_v = dz * cg + s_h * sg
    s_3 = s_h * cg - dz * sg
    chi_d = pi_h - math.atan((e_h + KIH * c[0]) / DH)
    psi_d = chi_d + _wrap(ref[11] - pi_h)
    theta_d = _clip(ref[10] + math.atan((e_v + KIV * c[1]) / DV), THMAX)
    u_d = ref[0] - KS * _clip(s_3, SLIM)
    r_d, q_d = ref_dot[11], ref_dot[10]
    us = max(u, UMIN)
    e_psi = _wrap(x[11] - psi_d)
    e_th = x[10] - theta_d
    e_u = u_d - u
    # yaw autopilot: PID pole placement on (Iz - r5 N_rdot) r_dot = r4 N_r u r + r3 N_dr u^2 delta_r
    m = P.Iz - P.r5_Nrdot
    kp = m * WPSI * WPSI
    kd = max(2.0 * ZPSI * WPSI * m + P.r4_Nr * us, 0.0)
    ki = KIPSI * WPSI * kp
    n_cmd = -P.r4_Nr * us * r_d - kp * e_psi - kd * (x[5] - r_d) - ki * c[2]
    delta_r = n_cmd / (us * us * P.r3_Ndr)
    # pitch autopilot: (Iy - r5 M_qdot) q_dot = r4 M_uq u q + z_CB B sin(theta) + r3 (M_ds - 2 M_db) u^2 delta_s
    m = P.Iy - P.r5_Mqdot
    kp = m * WTH * WTH + P.zB_B
    kd = max(2.0 * ZTH * WTH * m + P.r4_Muq * us, 0.0)
    ki = KITH * WTH * max(kp, 0.0)
    m_cmd = -P.zB_B * math.sin(theta_d) - P.r4_Muq * us * q_d - kp * e_th - kd * (x[4] - q_d) - ki * c[3]
    delta_s = m_cmd / (us * us * (P.r3_Mds - 2.0 * P.r3_Mdb))
    # surge: drag feedforward + PI on the speed error
    T = -P.r2_Xuu * u_d * abs(u_d) + (P.m - P.r3_Xudot) * (KU * e_u + KIU * c[4])
    new = np.array([_clip(c[0] + dt * e_h, LOSLIM), _clip(c[1] + dt * e_v, LOSLIM),
                    _clip(c[2] + dt * e_psi, ATTLIM), _clip(c[3] + dt * e_th, ATTLIM),
                    _clip(c[4] + dt * e_u, ULIM)])
    return np.array([T, delta_r, delta_s, -delta_s]), new


@dataclass(frozen=True, slots=True, kw_only=True)
class PidLosController:
    """The PID/LOS baseline bound to its own model parameters and gains.

    Parameters
    ----------
    vehicle : Vehicle
        The controller's own vehicle (e.g. with the campaign's parameter errors); default nominal.
    environment : Environment
        The controller's environment (density; its current is not used by the law).
    gains : PidLosGains
        Default: ``control/data/pid_los_gains.toml``.
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle("nps-auv-ii-paper"))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    gains: PidLosGains = field(default_factory=load_pid_los_gains)
    name: str = "pid-los"
    cparams: PaperParams = field(init=False, repr=False)
    gains_packed: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "cparams", paper_params(self.vehicle, self.environment))
        object.__setattr__(self, "gains_packed", pack_pid_los_gains(self.gains))
        assert isinstance(self.cparams, PaperParams)

    def initial_state(self) -> np.ndarray:
        """Integrators at rest: (5,) zeros."""
        return np.zeros(_N_STATES)

    def kernel_arguments(self):
        """(kind, initial cstate (5,), cparams, gains, variant) for the simulator's loop kernels."""
        return CONTROLLER_KIND_PID_LOS, self.initial_state(), self.cparams, self.gains_packed, 0

    def control(self, t, x, ref, ref_dot, state, *, dt: float, backend: str = "numba"):
        """Unsaturated command and the next controller state: ``(tau (4,), new_state (5,))``.

        ``state`` is not modified.  ``backend="numpy"`` uses ``pid_los_law()``.
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        ref = np.ascontiguousarray(ref, dtype=np.float64)
        ref_dot = np.ascontiguousarray(ref_dot, dtype=np.float64)
        if backend == "numpy":
            return pid_los_law(x, ref, ref_dot, self.cparams, self.gains_packed, state, dt)
        if backend != "numba":
            raise ConfigError(f"unknown backend {backend!r}; choose 'numba' or 'numpy'")
        from ..simulation._kernels.pid_los import pid_los_control
        cs = np.array(state, dtype=np.float64)
        tau = np.empty(4)
        pid_los_control(x, ref, ref_dot, self.cparams, self.gains_packed, cs, float(dt), tau)
        return tau, cs

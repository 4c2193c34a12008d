"""Baseline controller: decoupled PID heading, pitch (depth) and surge autopilots with
lookahead-based line-of-sight guidance along the reference curve.

This is the kind of autopilot used by MSS (``remus100.m``) and PythonVehicleSimulator
(``depthHeadingAutopilot``), designed after T. I. Fossen, *Handbook of Marine Craft Hydrodynamics
and Motion Control*, 2nd ed., Wiley 2021 (LOS guidance; PID pole placement
Kp = m w_n^2 - k, Kd = 2 zeta w_n m - d, Ki = (w_n/10) Kp).  Nothing is copied from those
projects; the equations are written once in ``auvtrack.control.pid_los_law`` (compiled into the
simulation loops); this module runs that source as Python (``pid_los_law()``) and defines the
frozen ``PidLosController`` whose gains come from ``control/data/pid_los_gains.toml``.

Why this baseline: it is what practitioners fly on torpedo AUVs, it uses the same reference
(position, attitude, speed and their rates) as the backstepping law, and it needs only the
controller's own model for gain scheduling, so the campaign's parameter errors affect both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ..config import TableReader, read_toml
from ..errors import ConfigError
from ..models.paper import PaperParams, paper_params
from ..vehicles import Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from .pid_los_law import N_PID_STATES, PidLosGainsRecord, pid_los_control

__all__ = ["PidLosGains", "load_pid_los_gains", "pid_los_gains_record", "pid_los_law", "PidLosController"]


def _shipped_defaults() -> dict[str, float]:
    """The defaults of ``PidLosGains``: the values of the shipped ``pid_los_gains.toml`` (the numbers
    live only there); ``[heading]``/``[pitch]`` keys get the axis in their field name."""
    ref = resources.files("auvtrack.control.data").joinpath("pid_los_gains.toml")
    with resources.as_file(ref) as p:
        data = read_toml(p)
    out = {k: float(v) for k, v in {**data["guidance"], **data["surge"]}.items() if k != "source"}
    for axis in ("heading", "pitch"):
        for key, value in data[axis].items():
            if key == "attitude_integral_limit_deg_s":
                out[key] = float(value)
            elif key.endswith("_rad_s"):  # omega_rad_s -> omega_heading_rad_s
                out[f"{key.removesuffix('_rad_s')}_{axis}_rad_s"] = float(value)
            elif key != "source":  # zeta -> zeta_heading
                out[f"{key}_{axis}"] = float(value)
    return out


_SHIPPED = _shipped_defaults()


@dataclass(frozen=True, slots=True, kw_only=True)
class PidLosGains:
    """Gains of the PID/LOS baseline (see the TOML file for the meaning and the sources).

    Lengths in m, rates in rad/s, angles in deg at this boundary (``_deg`` names).
    """

    lookahead_horizontal_m: float = _SHIPPED["lookahead_horizontal_m"]
    lookahead_vertical_m: float = _SHIPPED["lookahead_vertical_m"]
    ki_los_horizontal: float = _SHIPPED["ki_los_horizontal"]
    ki_los_vertical: float = _SHIPPED["ki_los_vertical"]
    los_integral_limit_m: float = _SHIPPED["los_integral_limit_m"]
    k_along: float = _SHIPPED["k_along"]
    along_limit_m: float = _SHIPPED["along_limit_m"]
    theta_max_deg: float = _SHIPPED["theta_max_deg"]
    omega_heading_rad_s: float = _SHIPPED["omega_heading_rad_s"]
    zeta_heading: float = _SHIPPED["zeta_heading"]
    ki_ratio_heading: float = _SHIPPED["ki_ratio_heading"]
    omega_pitch_rad_s: float = _SHIPPED["omega_pitch_rad_s"]
    zeta_pitch: float = _SHIPPED["zeta_pitch"]
    ki_ratio_pitch: float = _SHIPPED["ki_ratio_pitch"]
    attitude_integral_limit_deg_s: float = _SHIPPED["attitude_integral_limit_deg_s"]
    k_surge: float = _SHIPPED["k_surge"]
    ki_surge: float = _SHIPPED["ki_surge"]
    surge_integral_limit_m: float = _SHIPPED["surge_integral_limit_m"]
    min_surge_m_s: float = _SHIPPED["min_surge_m_s"]
    source: str = ""

    def __post_init__(self) -> None:
        for name in (
            "lookahead_horizontal_m",
            "lookahead_vertical_m",
            "omega_heading_rad_s",
            "zeta_heading",
            "omega_pitch_rad_s",
            "zeta_pitch",
            "min_surge_m_s",
            "theta_max_deg",
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"PID/LOS gain {name} must be a finite number > 0, got {v!r}")
        for name in (
            "ki_los_horizontal",
            "ki_los_vertical",
            "los_integral_limit_m",
            "k_along",
            "along_limit_m",
            "ki_ratio_heading",
            "ki_ratio_pitch",
            "attitude_integral_limit_deg_s",
            "k_surge",
            "ki_surge",
            "surge_integral_limit_m",
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"PID/LOS gain {name} must be a finite number >= 0, got {v!r}")
        if self.theta_max_deg >= 85.0:
            raise ConfigError(f"theta_max_deg must be < 85 deg (Euler kinematics), got {self.theta_max_deg!r}")


def pid_los_gains_record(g: PidLosGains) -> PidLosGainsRecord:
    """The law's named gains record, filled by field name (angles converted from the ``_deg`` fields)."""
    converted = {
        "attitude_integral_limit_rad_s": math.radians(g.attitude_integral_limit_deg_s),
        "theta_max_rad": math.radians(g.theta_max_deg),
    }
    return PidLosGainsRecord(
        **{
            name: float(converted[name] if name in converted else getattr(g, name))
            for name in PidLosGainsRecord._fields
        }
    )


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
    vals.update(
        k_surge=ts.float("k_surge", nonnegative=True),
        ki_surge=ts.float("ki_surge", nonnegative=True),
        surge_integral_limit_m=ts.float("surge_integral_limit_m", nonnegative=True),
        min_surge_m_s=ts.float("min_surge_m_s", positive=True, unit="m/s"),
    )
    sources.append(ts.str("source", ""))
    ts.finish()
    top.finish()
    return PidLosGains(**vals, source="; ".join(s for s in sources if s))


def pid_los_law(
    x: Any, ref: Any, ref_dot: Any, cparams: PaperParams, gains: PidLosGainsRecord, cstate: Any, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The PID/LOS law (``pid_los_control``) run as Python; ``cstate`` is not modified.

    Returns
    -------
    tau : (4,) ndarray  unsaturated [T, delta_r, delta_s, delta_b] [N, rad, rad, rad]
    new_cstate : (5,) ndarray  integrator states after this step
    """
    cs = np.array(cstate, dtype=np.float64)
    tau = np.empty(4)
    pid_los_control(
        np.asarray(x, dtype=float),
        np.asarray(ref, dtype=float),
        np.asarray(ref_dot, dtype=float),
        cparams,
        gains,
        cs,
        float(dt),
        tau,
    )
    return tau, cs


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

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle(default_vehicle()))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    gains: PidLosGains = field(default_factory=load_pid_los_gains)
    name: str = "pid-los"
    cparams: PaperParams = field(init=False, repr=False)
    gains_record: PidLosGainsRecord = field(init=False, repr=False)

    loop_kind: ClassVar[str] = "law"
    """Closed-loop kind of ``simulation.plants``: the law is compiled into the RK4 loop (``kernel_arguments()``)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "cparams", paper_params(self.vehicle, self.environment))
        object.__setattr__(self, "gains_record", pid_los_gains_record(self.gains))

    def initial_state(self) -> np.ndarray:
        """Integrators at rest: (5,) zeros."""
        return np.zeros(N_PID_STATES)

    def kernel_arguments(self) -> tuple[np.ndarray, PaperParams, PidLosGainsRecord, int]:
        """(initial cstate (5,), cparams, gains record, variant) for the simulator's loop kernels."""
        return self.initial_state(), self.cparams, self.gains_record, 0

    def control(self, t: Any, x: Any, ref: Any, ref_dot: Any, state: Any, *, dt: float, backend: str = "numba") -> Any:
        """Unsaturated command and the next controller state: ``(tau (4,), new_state (5,))``.

        ``state`` is not modified.  ``backend="numpy"`` uses ``pid_los_law()``.
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        ref = np.ascontiguousarray(ref, dtype=np.float64)
        ref_dot = np.ascontiguousarray(ref_dot, dtype=np.float64)
        if backend == "numpy":
            return pid_los_law(x, ref, ref_dot, self.cparams, self.gains_record, state, dt)
        if backend != "numba":
            raise ConfigError(f"unknown backend {backend!r}; choose 'numba' or 'numpy'")
        from .kernels import pid_los_kernel

        cs = np.array(state, dtype=np.float64)
        tau = np.empty(4)
        pid_los_kernel(x, ref, ref_dot, self.cparams, self.gains_record, cs, float(dt), tau)
        return tau, cs

"""Settings of the NMPC controller (``control/data/nmpc.toml``, docs/nmpc.md)."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ..config import TableReader, read_toml
from ..errors import ConfigError

__all__ = ["NmpcSettings", "load_nmpc_settings"]


@dataclass(frozen=True, slots=True)
class NmpcSettings:
    """Options of the NMPC (``control/data/nmpc.toml`` holds the defaults and their sources)."""

    control_period_s: float
    fine_steps: int
    coarse_steps: int
    coarse_step_periods: int
    max_rk4_step_s: float
    fin_limit_deg: float
    fin_rate_limit_deg_s: float
    shaft_min_fraction: float
    position_tolerance_m: float
    attitude_tolerance_deg: float
    fin_rate_tolerance_deg_s: float
    shaft_rate_tolerance_rpm_s: float
    disturbance_time_constant_s: float
    current_time_constant_s: float  # 0: no current in the prediction model
    qp_solver: str
    cold_start_iterations: int

    def __post_init__(self) -> None:
        if not (0.0 < self.fin_limit_deg <= 90.0):
            raise ConfigError(f"nmpc fin_limit_deg must be in (0, 90], got {self.fin_limit_deg!r}")
        if not (-1.0 <= self.shaft_min_fraction < 1.0):
            raise ConfigError(f"nmpc shaft_min_fraction must be in [-1, 1), got {self.shaft_min_fraction!r}")
        if self.qp_solver not in ("qpoases", "qrqp", "osqp", "daqp"):
            raise ConfigError(f"nmpc qp_solver must be qpoases, qrqp, osqp or daqp, got {self.qp_solver!r}")


def load_nmpc_settings(path: str | Path | None = None) -> NmpcSettings:
    """Read NMPC settings (default ``control/data/nmpc.toml``); unknown keys are rejected."""
    if path is None:
        with resources.as_file(resources.files("auvtrack.control.data").joinpath("nmpc.toml")) as p:
            data, where = read_toml(p), "nmpc.toml"
    else:
        data, where = read_toml(path), str(path)
    top = TableReader(data, where)
    out: dict[str, Any] = {}
    t = top.table("sampling")
    out.update(
        control_period_s=t.float("control_period_s", positive=True, hi=1.0, unit="s"),
        fine_steps=t.int("fine_steps", lo=1, hi=200),
        coarse_steps=t.int("coarse_steps", lo=0, hi=200),
        coarse_step_periods=t.int("coarse_step_periods", lo=1, hi=100),
        max_rk4_step_s=t.float("max_rk4_step_s", positive=True, unit="s"),
    )
    t.str("source", "")
    t.finish()
    t = top.table("limits")
    out.update(
        fin_limit_deg=t.float("fin_limit_deg", positive=True, unit="deg"),
        fin_rate_limit_deg_s=t.float("fin_rate_limit_deg_s", positive=True, unit="deg/s"),
        shaft_min_fraction=t.float("shaft_min_fraction", lo=-1.0, hi=0.999),
    )
    t.str("source", "")
    t.finish()
    t = top.table("tolerances")
    out.update(
        position_tolerance_m=t.float("position_m", positive=True, unit="m"),
        attitude_tolerance_deg=t.float("attitude_deg", positive=True, unit="deg"),
        fin_rate_tolerance_deg_s=t.float("fin_rate_deg_s", positive=True, unit="deg/s"),
        shaft_rate_tolerance_rpm_s=t.float("shaft_rate_rpm_s", positive=True, unit="rpm/s"),
    )
    t.str("source", "")
    t.finish()
    t = top.table("estimator")
    out.update(
        disturbance_time_constant_s=t.float("disturbance_time_constant_s", positive=True, unit="s"),
        current_time_constant_s=t.float("current_time_constant_s", nonnegative=True, unit="s"),
    )
    t.str("source", "")
    t.finish()
    t = top.table("solver")
    out.update(
        qp_solver=t.str("qp_solver", choices=("qpoases", "qrqp", "osqp", "daqp")),
        cold_start_iterations=t.int("cold_start_iterations", lo=1, hi=100),
    )
    t.str("source", "")
    t.finish()
    top.finish()
    return NmpcSettings(**out)

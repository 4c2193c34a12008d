"""Controller ``alos3d``: 3-D ALOS path following with heading and pitch autopilots (a baseline).

The MSS demo ``CRAFT/AUV/SIMremus100.m``, control method 4 (commit 736a3d1), as an algorithm:
3-D adaptive LOS guidance along a waypoint polyline (Fossen & Aguiar 2024,
:mod:`auvtrack.control.guidance.alos3d`), LOS observers that turn the stepwise pitch and heading
commands into smooth desired angles and rates (:mod:`~auvtrack.control.guidance.los_observer`), an
integral sliding-mode heading autopilot on the rudder
(:mod:`~auvtrack.control.autopilots.ismc_heading`), a PID pitch autopilot on the stern plane
(:mod:`~auvtrack.control.autopilots.pid_pitch`) and a constant shaft-speed command behind a rate
limit.  Nothing is copied from MSS; the numbers are in ``control/data/alos3d_remus100.toml``.

All internal state is explicit (:class:`Alos3dState`); :func:`alos3d_step` is pure and
``register_jitable``.  Plant input order (MSS ``remus100.m``): ``[delta_r, delta_s, n]`` [rad, rad, rpm].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from ..config import TableReader, read_toml
from ..errors import ConfigError
from .autopilots.ismc_heading import ismc_heading
from .autopilots.pid_pitch import pid_pitch, pid_pitch_gains, pitch_integral_step
from .guidance.alos3d import Alos3dGuidanceParams, alos3d_guidance
from .guidance.los_observer import los_observer

__all__ = [
    "Alos3dParams",
    "Alos3dState",
    "Alos3dConfig",
    "load_alos3d_config",
    "load_alos3d_config_for_plant",
    "alos3d_config_from_dict",
    "initial_alos3d_state",
    "alos3d_step",
    "ALOS3D_OUTPUT_LABELS",
]

ALOS3D_OUTPUT_LABELS = ("y_e", "z_e", "alpha_c_hat", "beta_c_hat", "waypoint_index")
"""Per-step outputs of :func:`alos3d_step` besides the command (path errors [m], estimates [rad])."""


class Alos3dParams(NamedTuple):
    """Everything the kernel needs, SI and rad; built by field name from :class:`Alos3dConfig`."""

    guidance: Alos3dGuidanceParams
    los_observer_gain: float  # K_f [1/s]
    yaw_rate_limit: float  # r_max [rad/s]
    k_nomoto: float  # [1/s]
    t_nomoto: float  # [s]
    heading_lambda: float  # [rad/s]
    phi_b: float  # [rad/s]
    k_d: float
    k_sigma: float
    kp_pitch: float  # [N m / rad]
    kd_pitch: float  # [N m s / rad]
    ki_pitch: float  # [N m / (rad s)]
    stern_plane_sign: float
    fin_limit: float  # [rad]
    shaft_command_rpm: float
    shaft_rate_limit_rpm_s: float
    shaft_max_rpm: float


class Alos3dState(NamedTuple):
    """Internal state of ``alos3d`` between control steps (MSS keeps it in ``persistent`` variables)."""

    waypoint_index: int  # active waypoint k (0-based): the segment runs from k to k+1
    alpha_hat: float  # vertical crab-angle estimate [rad]
    beta_hat: float  # horizontal crab-angle estimate [rad]
    theta_d: float  # LOS observer, pitch [rad]
    q_d: float  # [rad/s]
    psi_d: float  # LOS observer, heading [rad]
    r_d: float  # [rad/s]
    heading_integral: float  # integral of ssa(psi - psi_d) [rad s]
    pitch_integral: float  # integral of ssa(theta - theta_d) [rad s]
    shaft_rpm: float  # rate-limited shaft command [rpm]


@dataclass(frozen=True, slots=True, kw_only=True)
class Alos3dConfig:
    """Parameters of ``alos3d`` as read from TOML (degrees at this boundary, ``_deg`` names)."""

    lookahead_horizontal_m: float
    lookahead_vertical_m: float
    adaptation_gain_horizontal: float
    adaptation_gain_vertical: float
    estimate_limit_deg: float
    projection_margin_rad: float
    switch_radius_m: float
    los_observer_gain: float
    yaw_rate_limit_deg_s: float
    k_nomoto: float
    t_nomoto_s: float
    heading_lambda: float
    phi_b: float
    k_d: float
    k_sigma: float
    pitch_natural_frequency_rad_s: float
    pitch_damping_ratio: float
    pitch_integral_ratio: float
    pitch_inertia_kg_m2: float
    stern_plane_sign: float
    fin_limit_deg: float
    shaft_command_rpm: float
    shaft_rate_limit_rpm_s: float
    shaft_max_rpm: float
    source: str = ""

    def kernel_params(self) -> Alos3dParams:
        """The kernel's NamedTuple (SI, rad), built by field names."""
        g = Alos3dGuidanceParams(
            lookahead_horizontal_m=self.lookahead_horizontal_m,
            lookahead_vertical_m=self.lookahead_vertical_m,
            adaptation_gain_horizontal=self.adaptation_gain_horizontal,
            adaptation_gain_vertical=self.adaptation_gain_vertical,
            estimate_limit_rad=math.radians(self.estimate_limit_deg),
            projection_margin_rad=self.projection_margin_rad,
            switch_radius_m=self.switch_radius_m,
        )
        kp, kd, ki = pid_pitch_gains(
            self.pitch_inertia_kg_m2,
            self.pitch_natural_frequency_rad_s,
            self.pitch_damping_ratio,
            self.pitch_integral_ratio,
        )
        same = {f: float(getattr(self, f)) for f in Alos3dParams._fields if f in {x.name for x in fields(self)}}
        return Alos3dParams(
            guidance=g,
            yaw_rate_limit=math.radians(self.yaw_rate_limit_deg_s),
            t_nomoto=self.t_nomoto_s,
            kp_pitch=kp,
            kd_pitch=kd,
            ki_pitch=ki,
            fin_limit=math.radians(self.fin_limit_deg),
            **same,
        )


_TABLES = {
    "guidance": (
        ("lookahead_horizontal_m", "positive"),
        ("lookahead_vertical_m", "positive"),
        ("adaptation_gain_horizontal", "nonnegative"),
        ("adaptation_gain_vertical", "nonnegative"),
        ("estimate_limit_deg", "positive"),
        ("projection_margin_rad", "positive"),
        ("switch_radius_m", "positive"),
        ("los_observer_gain", "positive"),
        ("yaw_rate_limit_deg_s", "positive"),
    ),
    "heading": (
        ("k_nomoto", "nonzero"),  # signed: its sign is the rudder's turning direction
        ("t_nomoto_s", "positive"),
        ("lambda", "positive"),
        ("phi_b", "positive"),
        ("k_d", "nonnegative"),
        ("k_sigma", "nonnegative"),
    ),
    "pitch": (
        ("natural_frequency_rad_s", "positive"),
        ("damping_ratio", "positive"),
        ("integral_ratio", "nonnegative"),
        ("pitch_inertia_kg_m2", "positive"),
        ("stern_plane_sign", "sign"),
    ),
    "actuators": (
        ("fin_limit_deg", "positive"),
        ("shaft_command_rpm", "nonnegative"),
        ("shaft_rate_limit_rpm_s", "positive"),
        ("shaft_max_rpm", "positive"),
    ),
}
_RENAME = {
    "lambda": "heading_lambda",
    "natural_frequency_rad_s": "pitch_natural_frequency_rad_s",
    "damping_ratio": "pitch_damping_ratio",
    "integral_ratio": "pitch_integral_ratio",
}


def load_alos3d_config(path: str | Path | None = None) -> Alos3dConfig:
    """Read an ``alos3d`` parameter file (default ``control/data/alos3d_remus100.toml``); strict."""
    if path is None:
        ref = resources.files("auvtrack.control.data").joinpath("alos3d_remus100.toml")
        with resources.as_file(ref) as p:
            return alos3d_config_from_dict(read_toml(p), "alos3d_remus100.toml")
    return alos3d_config_from_dict(read_toml(path), str(path))


def load_alos3d_config_for_plant(plant: str) -> Alos3dConfig:
    """The shipped parameters ``control/data/alos3d_<plant>.toml`` of a registered full plant (``remus100``:
    MSS's numbers; ``npsauv``: derived from them by ``analysis.path_following_gains``).

    Raises
    ------
    ConfigError
        No parameter file is shipped for ``plant``.
    """
    name = f"alos3d_{plant}.toml"
    ref = resources.files("auvtrack.control.data").joinpath(name)
    if not ref.is_file():
        raise ConfigError(f"alos3d has no parameters for plant {plant!r} (no control/data/{name})")
    with resources.as_file(ref) as p:
        return alos3d_config_from_dict(read_toml(p), name)


def alos3d_config_from_dict(data: object, where: str) -> Alos3dConfig:
    """Strictly parse the tables ``[guidance]``, ``[heading]``, ``[pitch]``, ``[actuators]`` of ``data``."""
    top = TableReader(data, where)
    vals: dict[str, float] = {}
    sources = []
    for name, keys in _TABLES.items():
        t = top.table(name)
        for key, kind in keys:
            if kind == "sign":
                vals[_RENAME.get(key, key)] = t.float(key, lo=-1.0, hi=1.0)
            elif kind == "nonzero":
                vals[key] = t.float(key)
                if vals[key] == 0.0:
                    raise ConfigError(f"{where} [{name}]: key {key!r} must be nonzero, got 0")
            else:
                vals[_RENAME.get(key, key)] = t.float(
                    key, positive=kind == "positive", nonnegative=kind == "nonnegative"
                )
        sources.append(t.str("source", ""))
        t.finish()
    top.finish()
    return Alos3dConfig(**vals, source="; ".join(s for s in sources if s))


def initial_alos3d_state(psi0: float, shaft_rpm0: float) -> Alos3dState:
    """State at t = 0 as in the MSS demo: first waypoint active, estimates, rates and integrals zero,
    LOS observers at pitch 0 and the initial heading ``psi0`` [rad], shaft at ``shaft_rpm0``."""
    return Alos3dState(
        waypoint_index=0,
        alpha_hat=0.0,
        beta_hat=0.0,
        theta_d=0.0,
        q_d=0.0,
        psi_d=psi0,
        r_d=0.0,
        heading_integral=0.0,
        pitch_integral=0.0,
        shaft_rpm=shaft_rpm0,
    )


@register_jitable
def _clip(a: float, lim: float) -> float:
    return min(max(a, -lim), lim)


@register_jitable
def _shaft_step(n: float, command: float, rate_per_step: float, n_max: float) -> float:
    """Rate-limited shaft command: one step of at most ``rate_per_step`` towards ``command``, then |n| <= n_max."""
    if n < command:
        n = n + rate_per_step
    elif n > command:
        n = n - rate_per_step
    return _clip(n, n_max)


@register_jitable
def alos3d_step(
    x: np.ndarray, points: np.ndarray, s: Alos3dState, p: Alos3dParams, h: float
) -> tuple[tuple[float, float, float], Alos3dState, tuple[float, float, float, float, int]]:
    """One control step of ``alos3d`` (the order of operations of MSS SIMremus100.m, method 4).

    ``x`` holds at least the 12 Euler-angle states ``(u, v, w, p, q, r, x, y, z, phi, theta, psi)``.
    Returns the plant command ``(delta_r, delta_s, n)`` [rad, rad, rpm] held over the next step, the
    state for the next step, and ``(y_e, z_e, alpha_c_hat, beta_c_hat, waypoint_index)`` of this step.
    The pitch integral is advanced with the observer's *updated* pitch command, as in MSS.
    """
    q, r, theta, psi = x[4], x[5], x[10], x[11]
    delta_r, heading_integral = ismc_heading(
        psi,
        r,
        s.psi_d,
        s.r_d,
        0.0,
        s.heading_integral,
        p.k_d,
        p.k_sigma,
        p.heading_lambda,
        p.phi_b,
        p.k_nomoto,
        p.t_nomoto,
        h,
    )
    delta_s = _clip(pid_pitch(theta, q, s.theta_d, s.pitch_integral, p.kp_pitch, p.kd_pitch, p.ki_pitch), p.fin_limit)
    psi_ref, theta_ref, y_e, z_e, k_next, alpha_next, beta_next = alos3d_guidance(
        x[6], x[7], x[8], points, s.waypoint_index, s.alpha_hat, s.beta_hat, p.guidance, h
    )
    theta_d, q_d = los_observer(s.theta_d, s.q_d, theta_ref, h, p.los_observer_gain)
    psi_d, r_d = los_observer(s.psi_d, s.r_d, psi_ref, h, p.los_observer_gain)
    r_d = _clip(r_d, p.yaw_rate_limit)
    n = _shaft_step(s.shaft_rpm, p.shaft_command_rpm, p.shaft_rate_limit_rpm_s * h, p.shaft_max_rpm)
    new = Alos3dState(
        waypoint_index=k_next,
        alpha_hat=alpha_next,
        beta_hat=beta_next,
        theta_d=theta_d,
        q_d=q_d,
        psi_d=psi_d,
        r_d=r_d,
        heading_integral=heading_integral,
        pitch_integral=pitch_integral_step(s.pitch_integral, theta, theta_d, h),
        shaft_rpm=n,
    )
    command = (_clip(delta_r, p.fin_limit), p.stern_plane_sign * delta_s, n)
    return command, new, (y_e, z_e, s.alpha_hat, s.beta_hat, k_next)

"""Ocean-current options of ``simulate`` and ``reproduce``: a constant NED current or a first-order
Gauss-Markov current (``auvtrack.models.currents``), in the plant only (the controller is not told).

``--current-speed M_S`` / ``--current-direction-deg DEG`` give the constant current, or the Gauss-Markov
process's mean speed and mean direction with ``--current-model gauss-markov``, which also takes
``--current-time-constant S`` (T_V, and T_beta unless ``--current-direction-time-constant S``),
``--current-speed-noise`` [m/s/sqrt(s)], ``--current-direction-noise-deg`` [deg/sqrt(s)],
``--current-speed-max M_S`` and ``--current-seed N`` (the seed of the process's draws).  Degrees only
here, at the edge; every value is checked with the option's name (``ConfigError``: one line, exit 2).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import click
import numpy as np

from ..errors import ConfigError

__all__ = ["CURRENT_MODELS", "CurrentSpec", "current_options", "current_spec"]

CURRENT_MODELS = ("constant", "gauss-markov")

_GM_ONLY = (
    ("current_time_constant", "--current-time-constant"),
    ("current_direction_time_constant", "--current-direction-time-constant"),
    ("current_speed_noise", "--current-speed-noise"),
    ("current_direction_noise_deg", "--current-direction-noise-deg"),
    ("current_speed_max", "--current-speed-max"),
    ("current_seed", "--current-seed"),
)


@dataclass(frozen=True)
class CurrentSpec:
    """The plant's current of one run: ``model`` ``"none"``, ``"constant"`` or ``"gauss-markov"``.

    ``process``: the ``GaussMarkovCurrent`` (None for the others); ``mean_ned_m_s`` (3,) the constant current or
    the process's mean (its value at t = 0)."""

    model: str
    speed_m_s: float
    direction_deg: float
    mean_ned_m_s: tuple[float, float, float]
    process: Any = None
    seed: int | None = None

    @property
    def is_none(self) -> bool:
        return self.model == "none"

    def grid(self, n_steps: int, dt: float) -> np.ndarray:
        """(n_steps + 1, 3) NED current [m/s] on t_k = k dt (the Gauss-Markov draws of ``seed``)."""
        if self.process is None:
            return np.tile(np.asarray(self.mean_ned_m_s, dtype=np.float64), (int(n_steps) + 1, 1))
        grid: np.ndarray = self.process.sample(n_steps, dt, np.random.default_rng(self.seed))
        return grid

    def record(self) -> dict[str, Any]:
        """The JSON-ready record of ``summary.json["current"]``."""
        out: dict[str, Any] = dict(model=self.model, speed_m_s=self.speed_m_s, direction_deg=self.direction_deg)
        if self.process is not None:
            p = self.process
            out.update(
                speed_time_constant_s=p.speed_time_constant_s,
                direction_time_constant_s=p.direction_time_constant_s,
                speed_noise_m_s_sqrt_s=p.speed_noise,
                direction_noise_deg_sqrt_s=p.direction_noise_deg,
                speed_min_m_s=p.speed_min_m_s,
                speed_max_m_s=p.speed_max_m_s,
                seed=self.seed,
                sampling="exact Ornstein-Uhlenbeck transitions on the run's step grid (auvtrack.models.currents)",
            )
        return out


def current_options(constant_help: str) -> Callable[[Any], Any]:
    """The current options (``--current-speed``, ``--current-direction-deg``, ``--current-model`` and the
    Gauss-Markov parameters) as one decorator; ``constant_help`` says where a current applies."""
    opts = [
        click.option(
            "--current-speed", "current_speed", type=float, default=0.0, show_default=True, metavar="M_S",
            help=f"Ocean current in the plant [m/s] (the mean speed with --current-model gauss-markov); {constant_help}",
        ),
        click.option(
            "--current-direction-deg", "current_direction_deg", type=float, default=0.0, show_default=True,
            metavar="DEG", help="Direction the current flows towards [deg from north towards east] (the mean one).",
        ),
        click.option(
            "--current-model", "current_model", type=click.Choice(CURRENT_MODELS), default="constant",
            show_default=True,
            help="constant, or gauss-markov: speed and direction first-order Gauss-Markov processes about "
            "--current-speed / --current-direction-deg (MSS style; auvtrack.models.currents).",
        ),
        click.option(
            "--current-time-constant", "current_time_constant", type=float, default=None, metavar="S",
            help="Gauss-Markov time constant of the speed (and of the direction) [s] (required by gauss-markov).",
        ),
        click.option(
            "--current-direction-time-constant", "current_direction_time_constant", type=float, default=None,
            metavar="S", help="Gauss-Markov time constant of the direction [s] (default: --current-time-constant).",
        ),
        click.option(
            "--current-speed-noise", "current_speed_noise", type=float, default=None,
            help="Gauss-Markov white-noise intensity of the speed [m/s/sqrt(s)] (default 0).",
        ),
        click.option(
            "--current-direction-noise-deg", "current_direction_noise_deg", type=float, default=None,
            help="Gauss-Markov white-noise intensity of the direction [deg/sqrt(s)] (default 0).",
        ),
        click.option(
            "--current-speed-max", "current_speed_max", type=float, default=None, metavar="M_S",
            help="Upper bound of the Gauss-Markov speed [m/s] (default 5; the lower bound is 0).",
        ),
        click.option(
            "--current-seed", "current_seed", type=click.IntRange(min=0), default=None,
            help="Seed of the Gauss-Markov draws (default 0: a run is reproducible).",
        ),
    ]  # fmt: skip

    def decorate(f: Any) -> Any:
        for o in reversed(opts):
            f = o(f)
        return f

    return decorate


def _finite(name: str, value: float, *, lo: float, strict: bool = False) -> float:
    ok = math.isfinite(value) and (value > lo if strict else value >= lo)
    if not ok:
        raise ConfigError(f"{name} must be {'>' if strict else '>='} {lo:g} and finite, got {value!r}")
    return float(value)


def current_spec(kw: dict[str, Any]) -> CurrentSpec:
    """The current of the command's options (``kw``: the keyword arguments of :func:`current_options`).

    Raises ``ConfigError`` naming the option: a Gauss-Markov option without ``--current-model gauss-markov``,
    gauss-markov without ``--current-time-constant``, a non-finite or out-of-range value."""
    from ..models.currents import MAX_CURRENT_SPEED_M_S, GaussMarkovCurrent, current_ned_from_speed_direction

    model = kw["current_model"]
    speed = _finite("--current-speed", kw["current_speed"], lo=0.0)
    direction = kw["current_direction_deg"]
    if not math.isfinite(direction):
        raise ConfigError(f"--current-direction-deg must be finite, got {direction!r}")
    if speed > MAX_CURRENT_SPEED_M_S:
        raise ConfigError(f"--current-speed must be <= {MAX_CURRENT_SPEED_M_S:g} m/s, got {speed!r}")
    mean = current_ned_from_speed_direction(speed, direction)
    mean_t = (float(mean[0]), float(mean[1]), float(mean[2]))
    if model == "constant":
        given = [flag for key, flag in _GM_ONLY if kw[key] is not None]
        if given:
            raise ConfigError(f"{given[0]} applies to --current-model gauss-markov only")
        return CurrentSpec("none" if speed == 0.0 else "constant", speed, float(direction), mean_t)
    if kw["current_time_constant"] is None:
        raise ConfigError("--current-model gauss-markov needs --current-time-constant S (the process's time constant)")
    tv = _finite("--current-time-constant", kw["current_time_constant"], lo=0.0, strict=True)
    tb_given = kw["current_direction_time_constant"]
    tb = tv if tb_given is None else _finite("--current-direction-time-constant", tb_given, lo=0.0, strict=True)
    sv = _finite(
        "--current-speed-noise", 0.0 if kw["current_speed_noise"] is None else kw["current_speed_noise"], lo=0.0
    )
    sb_given = kw["current_direction_noise_deg"]
    sb = _finite("--current-direction-noise-deg", 0.0 if sb_given is None else sb_given, lo=0.0)
    vmax = MAX_CURRENT_SPEED_M_S if kw["current_speed_max"] is None else kw["current_speed_max"]
    if not (math.isfinite(vmax) and speed <= vmax <= MAX_CURRENT_SPEED_M_S):
        raise ConfigError(
            f"--current-speed-max must be in [--current-speed, {MAX_CURRENT_SPEED_M_S:g}] m/s, got {vmax!r}"
        )
    process = GaussMarkovCurrent(
        speed_m_s=speed,
        direction_deg=float(direction),
        speed_time_constant_s=tv,
        direction_time_constant_s=tb,
        speed_noise=sv,
        direction_noise_deg=sb,
        speed_max_m_s=float(vmax),
    )
    seed = 0 if kw["current_seed"] is None else int(kw["current_seed"])
    return CurrentSpec("gauss-markov", speed, float(direction), mean_t, process=process, seed=seed)

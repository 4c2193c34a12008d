"""Option objects of ``auvtrack.simulation.simulate()`` and ``auvtrack.simulation.simulate_batch()``.

Frozen, keyword-only, validated on construction (``ConfigError`` with the range and the unit).  They
replace the flat keywords of the earlier ``simulate()`` (issue #11 item 4):

| old keyword | new home |
|---|---|
| ``plant="full", plant_variant="corrected"`` | ``plant=Plant(name="full", variant="corrected")`` |
| ``fin_limit_rad`` | ``actuators=Actuators(fin_limit_rad=...)`` |
| ``fin_rate_limit_rad_s`` | ``actuators=Actuators(fin_rate_limit_rad_s=...)`` |
| ``prop_floor`` (``simulate_full``) | ``actuators=Actuators(prop_floor=...)`` |
| ``pitch_margin_rad`` | ``guards=Guards(pitch_margin_rad=...)`` |
| ``min_surge_m_s`` | ``guards=Guards(min_surge_m_s=...)`` |
| ``divergence_m`` | ``guards=Guards(divergence_m=...)`` |
| ``raise_on_failure`` | ``output=Output(raise_on_failure=...)`` |
| ``save_every`` (``simulate_batch``) | ``output=Output(save_every=...)`` |
| ``control_period_s`` (``simulate_full_sampled``) | the sampled controller's own period ``h`` |

>>> Guards(divergence_m=50.0).divergence_m
50.0
>>> Actuators(fin_limit_rad=float("nan"))
Traceback (most recent call last):
...
auvtrack.errors.ConfigError: Actuators.fin_limit_rad must be a number in (0, pi/2] rad (0 to 90 deg), got nan
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import ConfigError
from ..models.kinematics import DEFAULT_PITCH_MARGIN_RAD

__all__ = ["Plant", "Actuators", "Guards", "Output", "DEFAULT_MIN_SURGE_M_S", "DEFAULT_DIVERGENCE_M"]

DEFAULT_MIN_SURGE_M_S = 0.05
"""Closed loop stops with ``surge_too_low`` below this surge speed (the laws divide by u^2)."""
DEFAULT_DIVERGENCE_M = 1000.0
"""Closed loop stops with ``diverged`` when the position error exceeds this [m]."""


ACTUATOR_FIELDS = ("fin_limit_rad", "fin_rate_limit_rad_s", "prop_floor", "shaft_rate_limit_rpm_s")
"""The fields of ``Actuators``; a plant registers the ones it applies (``register_plant(actuator_fields=...)``)."""


def _number(owner: str, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{owner}.{name} must be a number, got {value!r}")
    return float(value)


@dataclass(frozen=True, slots=True, kw_only=True)
class Plant:
    """Which registered plant to simulate, and its variant.

    name : str
        A registered plant (``auvtrack.simulation.plants.registered_plants()``): ``"paper"`` (model (6)),
        ``"npsauv"`` (NPS AUV II, MSS npsauv.m), ``"remus100"`` (REMUS 100, MSS remus100.m), or ``"full"``:
        the full plant of the vehicle's model family.
    variant : str, optional
        The plant's variant (``"full"``/``"npsauv"``: ``"mss"`` reproduces npsauv.m, ``"corrected"`` is its
        sign-corrected form, docs/models.md); ``None``: the plant's default (the first it registers).
    """

    name: str = "paper"
    variant: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"Plant.name must be a registered plant name (a string), got {self.name!r}")
        if self.variant is not None and not isinstance(self.variant, str):
            raise ConfigError(f"Plant.variant must be a string or None, got {self.variant!r}")


@dataclass(frozen=True, slots=True, kw_only=True)
class Actuators:
    """What the loop does to the commands before the plant receives them.

    fin_limit_rad : float, optional
        Fin saturation [rad], in (0, pi/2]; ``None``: the vehicle's ``[actuators]`` limit.
    fin_rate_limit_rad_s : float, optional
        Fin rate limit [rad/s], >= 0 (0 = no limit); ``None``: the vehicle's.
    prop_floor : float, optional
        Full plant, law loop only: the shaft command is raised to at least ``prop_floor * u / 0.012``
        rad/s (advance ratio >= prop_floor; ``auvtrack.simulation.full``).  <= 0 or ``-inf``;
        ``None`` (default): no floor; a value given is recorded in the metadata with the shaft limit.
    shaft_rate_limit_rpm_s : float, optional
        Shaft speed rate limit [rpm/s], > 0 (``inf``: none), for plants that take the shaft speed as their
        input (the REMUS 100); ``None``: the vehicle file's, else none.

    Loops in which the controller commands the actuators itself (``constrained``, ``sampled``), and
    the full plant's open loop (its inputs are the actuator commands), reject explicit values.
    """

    fin_limit_rad: float | None = None
    fin_rate_limit_rad_s: float | None = None
    prop_floor: float | None = None
    shaft_rate_limit_rpm_s: float | None = None

    def __post_init__(self) -> None:
        if self.fin_limit_rad is not None:
            v = _number("Actuators", "fin_limit_rad", self.fin_limit_rad)
            if not (0.0 < v <= math.pi / 2):
                raise ConfigError(
                    f"Actuators.fin_limit_rad must be a number in (0, pi/2] rad (0 to 90 deg), got {self.fin_limit_rad!r}"
                )
            object.__setattr__(self, "fin_limit_rad", v)
        if self.fin_rate_limit_rad_s is not None:
            v = _number("Actuators", "fin_rate_limit_rad_s", self.fin_rate_limit_rad_s)
            if not (v >= 0.0 and math.isfinite(v)):
                raise ConfigError(
                    "Actuators.fin_rate_limit_rad_s must be a finite number >= 0 rad/s (0 = no limit), "
                    f"got {self.fin_rate_limit_rad_s!r}"
                )
            object.__setattr__(self, "fin_rate_limit_rad_s", v)
        if self.prop_floor is not None:
            v = _number("Actuators", "prop_floor", self.prop_floor)
            if math.isnan(v) or v > 0.0:
                raise ConfigError(
                    f"Actuators.prop_floor must be <= 0 (or -inf; advance ratio, no unit), got {self.prop_floor!r}"
                )
            object.__setattr__(self, "prop_floor", v)
        if self.shaft_rate_limit_rpm_s is not None:
            v = _number("Actuators", "shaft_rate_limit_rpm_s", self.shaft_rate_limit_rpm_s)
            if not v > 0.0:  # also rejects NaN
                raise ConfigError(
                    f"Actuators.shaft_rate_limit_rpm_s must be > 0 rpm/s (inf: no limit), got {self.shaft_rate_limit_rpm_s!r}"
                )
            object.__setattr__(self, "shaft_rate_limit_rpm_s", v)

    @property
    def given(self) -> tuple[str, ...]:
        """Names of the fields set explicitly (not ``None``)."""
        return tuple(n for n in ACTUATOR_FIELDS if getattr(self, n) is not None)

    def fin_limits(self, vehicle: Any) -> tuple[float, float]:
        """(fin limit [rad], fin rate limit [rad/s]): the values given, else the vehicle's ``[actuators]``."""
        act = vehicle.actuators
        fin = act.fin_limit_rad if self.fin_limit_rad is None else float(self.fin_limit_rad)
        rate = act.fin_rate_limit_rad_s if self.fin_rate_limit_rad_s is None else float(self.fin_rate_limit_rad_s)
        return fin, rate


@dataclass(frozen=True, slots=True, kw_only=True)
class Guards:
    """The run-status stops (``auvtrack.simulation.guards``): a run ends at the first sample that trips one.

    pitch_margin_rad : float
        ``singular_attitude`` when |theta| comes within this margin of 90 deg [rad], in [0, pi/2).
    min_surge_m_s : float
        Closed loop: ``surge_too_low`` below this surge speed [m/s], finite and >= 0 (the laws divide
        by u^2).  Open-loop runs use model (6)'s own floor (``guards.OPEN_LOOP_MIN_SURGE_M_S``).
    divergence_m : float
        Closed loop: ``diverged`` when the position error exceeds this [m], > 0 (``inf``: never).
    """

    pitch_margin_rad: float = DEFAULT_PITCH_MARGIN_RAD
    min_surge_m_s: float = DEFAULT_MIN_SURGE_M_S
    divergence_m: float = DEFAULT_DIVERGENCE_M

    def __post_init__(self) -> None:
        m = _number("Guards", "pitch_margin_rad", self.pitch_margin_rad)
        if not (0.0 <= m < math.pi / 2):
            raise ConfigError(f"Guards.pitch_margin_rad must be in [0, pi/2) rad (0 to 90 deg), got {m!r}")
        u = _number("Guards", "min_surge_m_s", self.min_surge_m_s)
        if not (math.isfinite(u) and u >= 0.0):
            raise ConfigError(f"Guards.min_surge_m_s must be a finite speed >= 0 m/s, got {u!r}")
        d = _number("Guards", "divergence_m", self.divergence_m)
        if not d > 0.0:  # also rejects NaN
            raise ConfigError(f"Guards.divergence_m must be a distance > 0 m (inf: never), got {d!r}")
        object.__setattr__(self, "pitch_margin_rad", m)
        object.__setattr__(self, "min_surge_m_s", u)
        object.__setattr__(self, "divergence_m", d)

    @property
    def pitch_limit_rad(self) -> float:
        """Largest |theta| a run may reach: pi/2 - pitch_margin_rad."""
        return math.pi / 2 - self.pitch_margin_rad

    def limits(self) -> dict[str, float]:
        """The three values by name (for the run-status messages)."""
        return dict(
            divergence_m=self.divergence_m, pitch_margin_rad=self.pitch_margin_rad, min_surge_m_s=self.min_surge_m_s
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class Output:
    """What a run returns.

    raise_on_failure : bool
        Raise ``SimulationError`` (carrying the partial result as ``partial_result``) when a run does not
        end ``ok``; ``False``: the result's ``status`` and ``message`` say how it ended.  For
        ``simulate_batch`` it applies to the whole batch (raised when any run failed).
    save_every : int
        ``simulate_batch`` only: store every ``save_every``-th sample (the metrics use every step);
        ``simulate`` stores every step (1).
    """

    raise_on_failure: bool = True
    save_every: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.raise_on_failure, bool):
            raise ConfigError(f"Output.raise_on_failure must be True or False, got {self.raise_on_failure!r}")
        if isinstance(self.save_every, bool) or not isinstance(self.save_every, int) or self.save_every < 1:
            raise ConfigError(f"Output.save_every must be an integer >= 1 (samples), got {self.save_every!r}")


def option(value: Any, cls: type, name: str) -> Any:
    """``value`` if it is a ``cls``, a default ``cls()`` for ``None``; otherwise a ``ConfigError``."""
    if value is None:
        return cls()
    if not isinstance(value, cls):
        raise ConfigError(
            f"{name} must be an auvtrack.simulation.{cls.__name__} (or None), got {type(value).__name__}; "
            f"e.g. {name}={cls.__name__}(...)"
        )
    return value

"""Backstepping gains (Sec. III-IV) as a frozen dataclass, its TOML loader and the named record.

The law (``auvtrack.control.backstepping_law``) reads its gains by name from a
``BacksteppingGainsRecord`` (a NamedTuple of floats numba compiles), built from the dataclass by
field name (``gains_record()``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import NamedTuple

from ..config import TableReader, read_toml
from ..errors import ConfigError

__all__ = [
    "BacksteppingGains",
    "BacksteppingGainsRecord",
    "load_gains",
    "gains_record",
    "GAIN_LABELS",
    "GAIN_KEYS",
]


class BacksteppingGainsRecord(NamedTuple):
    """The law's gains and limits by name, as the kernel reads them (SI, rad; ``wrap_angles`` 0 or 1)."""

    k: float
    k1: float
    k2: float
    k3: float
    c_zu1: float
    c_zu3: float
    c_zq1: float
    c_zq3: float
    c_zr1: float
    c_zr3: float
    c_p: float
    c_q: float
    c_r: float
    min_surge_m_s: float
    cos_theta_min: float
    fin_limit_rad: float
    wrap_angles: float


GAIN_LABELS: tuple[str, ...] = BacksteppingGainsRecord._fields

GAIN_KEYS: tuple[str, ...] = (
    "k",
    "k1",
    "k2",
    "k3",
    "c_zu1",
    "c_zu3",
    "c_zq1",
    "c_zq3",
    "c_zr1",
    "c_zr3",
    "c_p",
    "c_q",
    "c_r",
)


def _shipped_defaults() -> dict[str, float]:
    """The defaults of ``BacksteppingGains``: the values of the shipped ``paper_gains.toml``
    ([gains] and [limits]), so that the numbers live only in that file."""
    ref = resources.files("auvtrack.control.data").joinpath("paper_gains.toml")
    with resources.as_file(ref) as p:
        data = read_toml(p)
    values = {**data["gains"], **data["limits"]}
    return {k: float(v) for k, v in values.items() if k != "source"}


_SHIPPED = _shipped_defaults()


@dataclass(frozen=True, slots=True, kw_only=True)
class BacksteppingGains:
    """Gains of the backstepping law and the controller's validity limits.

    Attributes
    ----------
    k, k1 : float [1/s]
        K = diag(k), K1 = diag(k1) of the position virtual control (21).
    k2, k3 : float [1/s]
        K2, K3 of the attitude virtual control (18).
    c_zu1, c_zu3 : float
        Surge error gains of (28) [1/s], [s/m^2].
    c_zq1, c_zq3, c_zr1, c_zr3 : float
        Pitch / yaw rate error gains of (47), (48).
    c_p : float
        Roll-through-surge gain of (20).
    c_q, c_r : float
        Heave-through-pitch-rate (32) and sway-through-yaw-rate (33) gains.
    min_surge_m_s : float [m/s]
        Below |u| < min_surge_m_s the law (division by u^2 in (14), (15)) is not evaluated: NaN.
    pitch_margin_deg : float [deg]
        Closest approach of |theta| to 90 deg (J2^-1 of (18)) before the law returns NaN.
    fin_limit_deg : float [deg]
        Fin saturation applied by the simulator loop (the kernel is unsaturated).
    wrap_angles : bool
        ``False`` (default, the law as printed): the Euler-angle errors phi - phi_R, theta - theta_R,
        psi - psi_R enter the law as they are.  ``True`` (an auvtrack option, not in the paper): each
        is wrapped into [-pi, pi) first, ``e - 2 pi floor((e + pi) / (2 pi))``.  Identical while every
        |error| < pi; it matters only once an error reaches pi (``printed`` on Sec. IV near t = 198.6 s).
    source : str
    """

    k: float = _SHIPPED["k"]
    k1: float = _SHIPPED["k1"]
    k2: float = _SHIPPED["k2"]
    k3: float = _SHIPPED["k3"]
    c_zu1: float = _SHIPPED["c_zu1"]
    c_zu3: float = _SHIPPED["c_zu3"]
    c_zq1: float = _SHIPPED["c_zq1"]
    c_zq3: float = _SHIPPED["c_zq3"]
    c_zr1: float = _SHIPPED["c_zr1"]
    c_zr3: float = _SHIPPED["c_zr3"]
    c_p: float = _SHIPPED["c_p"]
    c_q: float = _SHIPPED["c_q"]
    c_r: float = _SHIPPED["c_r"]
    min_surge_m_s: float = _SHIPPED["min_surge_m_s"]
    pitch_margin_deg: float = _SHIPPED["pitch_margin_deg"]
    fin_limit_deg: float = _SHIPPED["fin_limit_deg"]
    wrap_angles: bool = False
    source: str = "Repoulias & Papadopoulos, Sec. IV"

    def __post_init__(self) -> None:
        for name in GAIN_KEYS:
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not math.isfinite(value)
                or value <= 0.0
            ):
                raise ConfigError(
                    f"gain {name} must be a finite number > 0 (the paper requires positive gains), got {value!r}"
                )
        if not (math.isfinite(self.min_surge_m_s) and self.min_surge_m_s > 0.0):
            raise ConfigError(f"min_surge_m_s must be > 0 m/s (the law divides by u^2), got {self.min_surge_m_s!r}")
        if not (0.0 < self.pitch_margin_deg < 90.0):
            raise ConfigError(f"pitch_margin_deg must be in (0, 90) deg, got {self.pitch_margin_deg!r}")
        if not (0.0 < self.fin_limit_deg <= 90.0):
            raise ConfigError(f"fin_limit_deg must be in (0, 90] deg, got {self.fin_limit_deg!r}")
        if not isinstance(self.wrap_angles, bool):
            raise ConfigError(f"wrap_angles must be true or false, got {self.wrap_angles!r}")

    @property
    def fin_limit_rad(self) -> float:
        return math.radians(self.fin_limit_deg)


def gains_record(gains: BacksteppingGains) -> BacksteppingGainsRecord:
    """The named record of the law's gains, filled by field name from the dataclass (and its derived limits)."""
    derived = {
        "cos_theta_min": math.cos(math.radians(90.0 - gains.pitch_margin_deg)),
        "fin_limit_rad": gains.fin_limit_rad,
        "wrap_angles": 1.0 if gains.wrap_angles else 0.0,
    }
    return BacksteppingGainsRecord(
        **{
            name: float(derived[name] if name in derived else getattr(gains, name))
            for name in BacksteppingGainsRecord._fields
        }
    )


def load_gains(path: str | Path | None = None) -> BacksteppingGains:
    """Read a gains TOML file (default: the paper's, ``control/data/paper_gains.toml``).

    Tables ``[gains]`` (every gain of ``BacksteppingGains``, ``source``) and ``[limits]``
    (``min_surge_m_s``, ``pitch_margin_deg``, ``fin_limit_deg``, ``source``) and the optional ``[law]``
    table (``wrap_angles``, default false: the law as printed).  Unknown keys are rejected.
    """
    if path is None:
        ref = resources.files("auvtrack.control.data").joinpath("paper_gains.toml")
        with resources.as_file(ref) as p:
            data, where = read_toml(p), "paper_gains.toml"
    else:
        data, where = read_toml(path), str(path)
    top = TableReader(data, where)
    tg = top.table("gains")
    values = {name: tg.float(name, positive=True) for name in GAIN_KEYS}
    source = tg.str("source", "")
    tg.finish()
    tl = top.table("limits", None)
    limits = dict(
        min_surge_m_s=tl.float("min_surge_m_s", _SHIPPED["min_surge_m_s"], positive=True, unit="m/s"),
        pitch_margin_deg=tl.float("pitch_margin_deg", _SHIPPED["pitch_margin_deg"], positive=True, hi=89.0, unit="deg"),
        fin_limit_deg=tl.float("fin_limit_deg", _SHIPPED["fin_limit_deg"], positive=True, hi=90.0, unit="deg"),
    )
    tl.str("source", "")
    tl.finish()
    tw = top.table("law", None)
    wrap = tw.bool("wrap_angles", False)
    tw.finish()
    top.finish()
    return BacksteppingGains(**values, **limits, wrap_angles=wrap, source=source)

"""Campaign spec tables: the value types and the strict readers of each TOML table (``_spec`` composes them).

Every problem is a ``ConfigError`` naming the file, the table and the key.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..config import TableReader
from ..control.names import BACKSTEPPING_NAMES, CONTROLLER_NAMES
from ..errors import ConfigError
from ._spec_vehicles import fin_default, plant_vehicles

CONSTRAINED = "constrained"
"""The actuator-aware law (``control.constrained``): full plant only."""
BATCH_KINDS = (*CONTROLLER_NAMES, CONSTRAINED)
"""Controllers a campaign flies in batches on the batch kernels (``simulation.simulate_batch``)."""
PATH_FOLLOWING_KINDS = ("alos3d", "nmpc")
"""Baselines flown one run at a time through their own run functions, on a path-following scenario only
(``campaign._pathrun``): ALOS path following (waypoints) and nonlinear MPC."""
CONTROLLER_KINDS = (*BATCH_KINDS, *PATH_FOLLOWING_KINDS)
"""Values of ``kind`` in a ``[[controller]]`` table: the controller names, ``constrained`` (plant = \"full\")
and the baselines ``alos3d`` and ``nmpc`` (a path-following scenario)."""
MAX_DURATION_S = 3600.0
"""Largest ``duration_s`` (and ``--duration``): what runs within 24 GiB with 16 references, 2 workers and
50-run batches at dt_s = 0.01 (references are held on the whole simulation grid; see docs/campaigns.md)."""
PARAMETER_SIGN_MODES = ("plus", "minus", "random", "uniform")
INITIAL_SIGN_MODES = ("plus", "minus", "random")
MAX_RUNS = 10_000_000
MAX_REFERENCES = 16

METRICS = (
    "final_position_error_m",
    "max_position_error_m",
    "final_euler_error_deg",
    "max_euler_error_deg",
    "settle_time_s",
    "rudder_saturated_fraction",
    "stern_saturated_fraction",
    "end_time_s",
    "parameter_error_rms",
    "current_speed_m_s",
    "max_abs_shaft_cmd_rpm",
    "max_abs_fin_cmd_deg",
    "position_error_trace_m",
    "euler_error_trace_deg",
)
"""Metrics a campaign can keep (``[metrics] keep``)."""
REQUIRED_METRICS = ("final_position_error_m", "max_position_error_m", "final_euler_error_deg")
"""Always kept."""


PLANTS = ("paper", "full", "design")
"""``[scenario] plant``: ``paper`` model (6) with ``vehicle``; ``full`` the full plant registered for the
vehicle's model family (``simulation.plants``: the NPS AUV II of MSS npsauv.m, the REMUS 100 of MSS
remus100.m), with its actuators; ``design`` model (6) with the vehicle's design model (``design_vehicle``)."""
CURRENT_MODELS = ("constant", "gauss-markov")


@dataclass(frozen=True, slots=True)
class Distribution:
    """A scalar to sample: ``fixed`` (one value), ``uniform`` [lo, hi] or ``choice`` among values."""

    kind: str
    values: tuple[float, ...]

    def to_json(self):
        return {"kind": self.kind, "values": list(self.values)}

    @property
    def lo(self) -> float:
        return min(self.values)

    @property
    def hi(self) -> float:
        return max(self.values)

    def draw(self, rng) -> float:
        """One value from ``rng`` (a ``numpy.random.Generator``); always consumes one draw."""
        x = rng.random()
        if self.kind == "fixed":
            return self.values[0]
        if self.kind == "uniform":
            return self.values[0] + (self.values[1] - self.values[0]) * x
        return self.values[min(int(x * len(self.values)), len(self.values) - 1)]


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerSpec:
    """One controller of the campaign: ``kind`` is one of ``CONTROLLER_NAMES``; gains file or built-in."""

    name: str
    kind: str
    gains: str = "default"
    gains_path: Path | None = None

    @property
    def is_backstepping(self) -> bool:
        return self.kind in BACKSTEPPING_NAMES

    @property
    def is_constrained(self) -> bool:
        return self.kind == CONSTRAINED

    @property
    def variant(self) -> str:
        """The backstepping variant (``printed`` / ``corrected``), ``"none"`` for pid-los."""
        return self.kind if self.is_backstepping else "none"


def _jsonable(v: object) -> object:
    if isinstance(v, Distribution):
        return v.to_json()
    if isinstance(v, ControllerSpec):
        return {"name": v.name, "kind": v.kind, "gains": v.gains}
    if isinstance(v, Path):
        return str(v)
    if isinstance(v, (tuple, list)):
        return [_jsonable(x) for x in v]
    return v


def _check_grid(duration: float, dt: float, envelope_dt: float, key: str) -> None:
    n = round(duration / dt)
    if n < 1 or abs(n * dt - duration) > 1e-9 * max(1.0, duration):
        raise ConfigError(f"{key} = {duration} s is not a whole number of steps of dt_s = {dt} s")
    se = max(1, round(envelope_dt / dt))
    if n % se:
        raise ConfigError(
            f"{key} = {duration} s is not a whole number of envelope_dt_s = {envelope_dt} s "
            "samples; choose a duration that is"
        )


def _distribution(
    t: TableReader,
    key: str,
    default,
    *,
    lo: float,
    hi: float,
    unit: str,
    allow: tuple[str, ...] = ("fixed", "uniform", "choice"),
) -> Distribution:
    """A number, ``{uniform = [lo, hi]}`` or ``{choice = [a, b, ...]}``; every value in [lo, hi]."""
    raw = t.raw(key, default)
    where = f"{t.where}: key '{key}'"
    if isinstance(raw, bool):
        raise ConfigError(
            f"{where} must be a number [{unit}] or a table {{uniform = [lo, hi]}} / {{choice = [...]}}, got {raw!r}"
        )
    if isinstance(raw, (int, float)):
        d = Distribution("fixed", (float(raw),))
    elif isinstance(raw, dict):
        if len(raw) != 1 or next(iter(raw)) not in ("uniform", "choice"):
            raise ConfigError(
                f"{where} must be {{uniform = [lo, hi]}} or {{choice = [values]}}, "
                f"got keys {sorted(raw)}; allowed: choice, uniform"
            )
        kind, vals = next(iter(raw.items()))
        if (
            not isinstance(vals, list)
            or not vals
            or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in vals)
        ):
            raise ConfigError(f"{where}.{kind} must be a list of numbers [{unit}], got {vals!r}")
        if kind == "uniform" and (len(vals) != 2 or not vals[0] <= vals[1]):
            raise ConfigError(f"{where}.uniform must be [lo, hi] with lo <= hi, got {vals!r}")
        d = Distribution(kind, tuple(float(x) for x in vals))
    else:
        raise ConfigError(f"{where} must be a number [{unit}] or a distribution table, got {raw!r}")
    if d.kind not in allow:
        raise ConfigError(f"{where}: a {d.kind} distribution is not allowed here; use one of {', '.join(allow)}")
    if not all(math.isfinite(v) for v in d.values):
        raise ConfigError(f"{where} must be finite, got {list(d.values)}")
    if d.lo < lo or d.hi > hi:
        raise ConfigError(
            f"{where} = {list(d.values)} is outside the physically meaningful range [{lo:g}, {hi:g}] {unit}"
        )
    return d


def _vec(t: TableReader, key: str, default, hi: float, unit: str) -> tuple[float, float, float]:
    v = t.vector(key, 3, default, unit=unit)
    if any(x < 0 for x in v):
        raise ConfigError(f"{t.where}: key '{key}' gives magnitudes (signs come from 'signs'); got {list(v)}")
    if any(x > hi for x in v):
        raise ConfigError(
            f"{t.where}: key '{key}' = {list(v)} exceeds {hi:g} {unit}, beyond a meaningful initial tracking error"
        )
    return (v[0], v[1], v[2])


def read_scenario(top: TableReader, base_dir: Path, digests: dict[str, str]) -> dict[str, Any]:
    """``[scenario]``: trajectory, plant, vehicles and the simulation grid (keys of ``CampaignSpec``)."""
    from ..planning import builtin_scenarios

    ts = top.table("scenario")
    trajectory = ts.str("trajectory", "paper-helix")
    trajectory_path = None
    if trajectory not in builtin_scenarios():
        trajectory_path = (base_dir / trajectory).resolve()
        if not trajectory_path.is_file():
            raise ConfigError(
                f"{ts.where}: key 'trajectory' = {trajectory!r} is neither a built-in scenario "
                f"({', '.join(builtin_scenarios())}) nor a scenario file"
            )
        digests["trajectory"] = hashlib.sha256(trajectory_path.read_bytes()).hexdigest()
    plan_mode = ts.str("plan_mode", None, choices=("paper", "consistent"))
    plant = ts.str("plant", "paper", choices=PLANTS)
    vs = plant_vehicles(ts, plant, base_dir, digests)
    pv, dv, definition = vs.pop("_pv"), vs.pop("_dv"), vs.pop("_plant")
    env_default = getattr(pv, "default_environment", None) or ""
    environment = ts.str("environment", env_default)
    design_environment = ts.str("design_environment", environment if plant == "paper" else dv.default_environment)
    fin_lim = fin_default(plant, pv, dv, definition)
    out = dict(
        trajectory=trajectory,
        trajectory_path=trajectory_path,
        plan_mode=plan_mode,
        **vs,
        environment=environment,
        plant=plant,
        design_environment=design_environment,
        duration_s=ts.float("duration_s", positive=True, hi=MAX_DURATION_S, unit="s"),
        dt_s=ts.float("dt_s", 0.01, positive=True, hi=1.0, unit="s"),
        fin_limit_deg=ts.float("fin_limit_deg", fin_lim, positive=True, hi=90.0, unit="deg"),
        fin_rate_limit_deg_s=ts.float("fin_rate_limit_deg_s", 0.0, nonnegative=True, unit="deg/s"),
        divergence_m=ts.float("divergence_m", 100.0, positive=True, unit="m"),
    )
    ts.finish()
    if definition is not None and "fin_limit_rad" not in definition.actuator_fields and out["fin_limit_deg"] != fin_lim:
        raise ConfigError(
            f"{ts.where}: key 'fin_limit_deg' = {out['fin_limit_deg']:g}: the full plant of {out['vehicle']!r} "
            f"limits its fins itself ({fin_lim:g} deg, the vehicle file's); leave the key out"
        )
    return out


def _read_controller(t: TableReader, base_dir: Path, digests: dict[str, str], plant: str) -> ControllerSpec:
    raw_kind = t.raw("kind", None)
    if raw_kind == "backstepping":
        raise ConfigError(
            f'{t.where}: kind = "backstepping" was renamed: use kind = "printed" (the law as '
            "printed) or kind = \"corrected\" (docs/campaigns.md); the 'variant' key is gone"
        )
    if "variant" in t.data:
        raise ConfigError(
            f"{t.where}: the key 'variant' is gone: the kind names the law, kind = "
            f"{' or '.join(repr(n) for n in BACKSTEPPING_NAMES)}"
        )
    kind = t.str("kind", choices=CONTROLLER_KINDS)
    if kind == CONSTRAINED and plant != "full":
        raise ConfigError(
            f'{t.where}: kind = "constrained" allocates to the full plant\'s actuators; set [scenario] plant = "full"'
        )
    cname = t.str("name", kind)
    gains = t.str("gains", "default")
    gpath = None
    if gains != "default":
        gpath = (base_dir / gains).resolve()
        if not gpath.is_file():
            raise ConfigError(f"{t.where}: key 'gains' = {gains!r}: file not found (or use \"default\")")
        digests[f"gains:{cname}"] = hashlib.sha256(gpath.read_bytes()).hexdigest()
    t.finish()
    if not cname or any(c in cname for c in "/\\ :"):
        raise ConfigError(f"{t.where}: key 'name' = {cname!r} must be non-empty without '/', '\\', ':' or spaces")
    return ControllerSpec(name=cname, kind=kind, gains=gains, gains_path=gpath)


def read_controllers(
    top: TableReader, where: str, base_dir: Path, digests: dict[str, str], plant: str
) -> tuple[ControllerSpec, ...]:
    """The ``[[controller]]`` tables (at least one, unique names)."""
    raw_ctrl = top.raw("controller")
    if not isinstance(raw_ctrl, list) or not raw_ctrl:
        raise ConfigError(f"{where}: 'controller' must be one or more [[controller]] tables")
    controllers = tuple(
        _read_controller(TableReader(item, f"{where} [[controller]] #{i + 1}"), base_dir, digests, plant)
        for i, item in enumerate(raw_ctrl)
    )
    names = [c.name for c in controllers]
    if len(set(names)) != len(names):
        raise ConfigError(f"{where}: controller names must be unique, got {names}")
    return controllers


GAUSS_MARKOV_KEYS = (
    "speed_time_constant_s",
    "direction_time_constant_s",
    "speed_noise",
    "direction_noise_deg",
    "speed_min_m_s",
    "speed_max_m_s",
)
"""Keys of ``[sample.current]`` that apply to ``model = "gauss-markov"`` only."""
MAX_CURRENT_TIME_CONSTANT_S = 1.0e6
MAX_SPEED_NOISE = 1.0  # m/s/sqrt(s): a stationary spread sigma sqrt(T/2) of metres per second for T = 2 s
MAX_DIRECTION_NOISE_DEG = 180.0  # deg/sqrt(s)
MAX_CURRENT_M_S = 2.0


def _read_gauss_markov(tcur: TableReader, plant: str, speed: Distribution) -> dict[str, Any]:
    """The Gauss-Markov keys (``models.currents.GaussMarkovCurrent``): time constants, noise intensities and
    the speed bounds, each with its unit and range; the sampled mean speeds must lie inside the bounds."""
    if plant != "full":
        raise ConfigError(f'{tcur.where}: model = "gauss-markov" needs [scenario] plant = "full"')
    tmax = MAX_CURRENT_TIME_CONSTANT_S
    out: dict[str, Any] = dict(
        current_time_constants_s=(
            tcur.float("speed_time_constant_s", positive=True, hi=tmax, unit="s"),
            tcur.float("direction_time_constant_s", positive=True, hi=tmax, unit="s"),
        ),
        current_noise=(
            tcur.float("speed_noise", nonnegative=True, hi=MAX_SPEED_NOISE, unit="m/s/sqrt(s)"),
            tcur.float("direction_noise_deg", nonnegative=True, hi=MAX_DIRECTION_NOISE_DEG, unit="deg/sqrt(s)"),
        ),
    )
    lo = tcur.float("speed_min_m_s", speed.lo, nonnegative=True, hi=MAX_CURRENT_M_S, unit="m/s")
    hi = tcur.float("speed_max_m_s", speed.hi, nonnegative=True, hi=MAX_CURRENT_M_S, unit="m/s")
    if not lo <= speed.lo <= speed.hi <= hi:
        raise ConfigError(
            f"{tcur.where}: the Gauss-Markov speed bounds [speed_min_m_s, speed_max_m_s] = [{lo:g}, {hi:g}] m/s "
            f"must contain the sampled mean speeds speed_m_s = [{speed.lo:g}, {speed.hi:g}] m/s"
        )
    out["current_speed_bounds_m_s"] = (lo, hi)
    return out


def _read_current(sample: TableReader, plant: str) -> dict[str, Any]:
    """``[sample.current]``: the mean speed and direction distributions, and the model: ``constant``
    (the draw for the whole run) or ``gauss-markov`` (first-order processes about the draw)."""
    tcur = sample.table("current", None)
    out: dict[str, Any] = dict(
        current_speed_m_s=_distribution(tcur, "speed_m_s", 0.0, lo=0.0, hi=MAX_CURRENT_M_S, unit="m/s"),
        current_direction_deg=_distribution(tcur, "direction_deg", 0.0, lo=-360.0, hi=360.0, unit="deg"),
        current_model=tcur.str("model", "constant", choices=CURRENT_MODELS),
    )
    if out["current_model"] == "gauss-markov":
        out.update(_read_gauss_markov(tcur, plant, out["current_speed_m_s"]))
    else:
        stray = [k for k in GAUSS_MARKOV_KEYS if k in tcur.data]
        if stray:
            raise ConfigError(
                f"{tcur.where}: key '{stray[0]}' applies to model = \"gauss-markov\" only (this current is "
                f'"{out["current_model"]}"); remove it or set model = "gauss-markov"'
            )
    tcur.finish()
    return out


def read_sample(top: TableReader, divergence_m: float, plant: str) -> dict[str, Any]:
    """``[sample.*]``: parameter errors, initial errors, current, trajectory choices."""
    sample = top.table("sample", None)
    tp = sample.table("parameter_error", None)
    out: dict[str, Any] = dict(
        parameter_fraction=_distribution(
            tp, "fraction", 0.10, lo=0.0, hi=0.9, unit="(relative)", allow=("fixed", "uniform")
        ),
        parameter_signs=tp.str("signs", "random", choices=PARAMETER_SIGN_MODES),
        rigid_body_fraction=tp.float("rigid_body_fraction", 0.0, nonnegative=True, hi=0.5),
    )
    tp.finish()
    ti = sample.table("initial_error", None)
    out.update(
        initial_position_m=_vec(ti, "position_m", (0.3, 0.3, 0.2), divergence_m, "m"),
        initial_euler_deg=_vec(ti, "euler_deg", (2.0, 2.0, 2.0), 45.0, "deg"),
        initial_linear_velocity_m_s=_vec(ti, "linear_velocity_m_s", (0.1, 0.01, 1e-3), 1.0, "m/s"),
        initial_angular_velocity_rad_s=_vec(ti, "angular_velocity_rad_s", (0.0, 0.0, 0.0), 0.5, "rad/s"),
        initial_signs=ti.str("signs", "plus", choices=INITIAL_SIGN_MODES),
        initial_scale=_distribution(ti, "scale", 1.0, lo=0.0, hi=10.0, unit="(factor)", allow=("fixed", "uniform")),
        initial_scale_to_vehicle=ti.bool("scale_to_vehicle", False),
    )
    ti.finish()
    out.update(_read_current(sample, plant))
    ttr = sample.table("trajectory", None)
    out["trajectory_parameters"] = tuple(
        (key, _distribution(ttr, key, ..., lo=-1e6, hi=1e6, unit="(curve units)", allow=("fixed", "choice")))
        for key in sorted(ttr.data)
    )
    ttr.finish()
    sample.finish()
    return out


def read_metrics(top: TableReader) -> dict[str, Any]:
    """``[metrics]``: kept metrics, settle threshold, trace sampling, worst runs listed."""
    tm = top.table("metrics", None)
    keep_raw = tm.raw("keep", list(METRICS))
    if not isinstance(keep_raw, list) or any(not isinstance(k, str) for k in keep_raw):
        raise ConfigError(f"{tm.where}: key 'keep' must be a list of metric names, got {keep_raw!r}")
    for k in keep_raw:
        if k not in METRICS:
            raise ConfigError(f"{tm.where}: key 'keep' names unknown metric {k!r}; allowed: {', '.join(METRICS)}")
    out = dict(
        keep=tuple(m for m in METRICS if m in keep_raw or m in REQUIRED_METRICS),
        settle_position_m=tm.float("settle_position_m", 0.05, positive=True, unit="m"),
        envelope_dt_s=tm.float("envelope_dt_s", 1.0, positive=True, unit="s"),
        worst_runs=tm.int("worst_runs", 5, lo=0, hi=1000),
    )
    tm.finish()
    return out

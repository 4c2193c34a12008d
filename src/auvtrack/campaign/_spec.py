"""Campaign specification: the strict TOML format (``docs/campaigns.md``) -> frozen ``CampaignSpec``.

Every problem is a ``ConfigError`` naming the file, the table and the key.
The spec hash (``CampaignSpec.hash()``) is the SHA-256 of a canonical JSON form of every
resolved value (defaults included, overrides applied) plus the contents of every file the spec
refers to (scenario, gains); it guards resuming a campaign in the same directory.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._version import __version__
from ..config import TableReader, read_toml
from ..errors import ConfigError

__all__ = [
    "Distribution",
    "ControllerSpec",
    "CampaignSpec",
    "load_campaign_spec",
    "spec_from_dict",
    "spec_from_manifest",
    "CONTROLLER_KINDS",
    "MAX_DURATION_S",
    "PARAMETER_SIGN_MODES",
    "INITIAL_SIGN_MODES",
    "METRICS",
    "REQUIRED_METRICS",
]

from ..control.names import BACKSTEPPING_NAMES, CONTROLLER_NAMES

CONTROLLER_KINDS = CONTROLLER_NAMES
"""Values of ``kind`` in a ``[[controller]]`` table: the one vocabulary of controller names."""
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
    "position_error_trace_m",
    "euler_error_trace_deg",
)
"""Metrics a campaign can keep (``[metrics] keep``)."""
REQUIRED_METRICS = ("final_position_error_m", "max_position_error_m", "final_euler_error_deg")
"""Always kept."""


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
    def variant(self) -> str:
        """The backstepping variant (``printed`` / ``corrected``), ``"none"`` for pid-los."""
        return self.kind if self.is_backstepping else "none"


@dataclass(frozen=True, slots=True, kw_only=True)
class CampaignSpec:
    """A parsed campaign file (see ``docs/campaigns.md`` for every key and its unit)."""

    name: str
    description: str
    runs: int
    master_seed: int
    trajectory: str
    trajectory_path: Path | None
    plan_mode: str | None
    vehicle: str
    environment: str
    plant: str
    duration_s: float
    dt_s: float
    fin_limit_deg: float
    fin_rate_limit_deg_s: float
    divergence_m: float
    controllers: tuple[ControllerSpec, ...]
    parameter_fraction: Distribution
    parameter_signs: str
    rigid_body_fraction: float
    initial_position_m: tuple[float, float, float]
    initial_euler_deg: tuple[float, float, float]
    initial_linear_velocity_m_s: tuple[float, float, float]
    initial_angular_velocity_rad_s: tuple[float, float, float]
    initial_signs: str
    initial_scale: Distribution
    current_speed_m_s: Distribution
    current_direction_deg: Distribution
    trajectory_parameters: tuple[tuple[str, Distribution], ...]
    keep: tuple[str, ...]
    settle_position_m: float
    envelope_dt_s: float
    worst_runs: int
    source_text: str = ""
    file_digests: tuple[tuple[str, str], ...] = ()
    overrides: tuple[tuple[str, Any], ...] = field(default=())
    base_dir: str = ""

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s / self.dt_s))

    @property
    def save_every(self) -> int:
        """Stored-sample decimation used for the traces and the stored-sample metrics."""
        return max(1, int(round(self.envelope_dt_s / self.dt_s)))

    def with_overrides(
        self,
        *,
        runs: int | None = None,
        duration_s: float | None = None,
        controllers: list[str] | tuple[str, ...] | None = None,
    ) -> CampaignSpec:
        """``--runs`` / ``--duration`` / ``--controller``: a new spec (the overrides are part of the hash).

        ``controllers`` (``--controller NAME``, repeatable) keeps only the named controllers, in the
        given order (the first is the campaign's subject); a name is a ``[[controller]]`` name of the
        spec or one of ``CONTROLLER_NAMES`` (that controller with its default gains).
        """
        changes: dict[str, Any] = {}
        ov = dict(self.overrides)
        if controllers:
            by_name = {c.name: c for c in self.controllers}
            chosen = []
            for n in controllers:
                if n in by_name:
                    chosen.append(by_name[n])
                elif n in CONTROLLER_NAMES:
                    chosen.append(ControllerSpec(name=n, kind=n))
                else:
                    raise ConfigError(
                        f"--controller {n!r}: not a controller of this spec ({', '.join(by_name)}) "
                        f"nor one of {', '.join(CONTROLLER_NAMES)}"
                    )
            if len(set(controllers)) != len(controllers):
                raise ConfigError(f"--controller names must be unique, got {list(controllers)}")
            changes["controllers"] = tuple(chosen)
            ov["controllers"] = list(controllers)
        if runs is not None:
            if isinstance(runs, bool) or not isinstance(runs, int) or not (1 <= runs <= MAX_RUNS):
                raise ConfigError(f"--runs must be an integer in [1, {MAX_RUNS}], got {runs!r}")
            changes["runs"] = runs
            ov["runs"] = runs
        if duration_s is not None:
            if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
                raise ConfigError(f"--duration must be a number of seconds > 0, got {duration_s!r}")
            if duration_s > MAX_DURATION_S:
                raise ConfigError(
                    f"--duration {duration_s:g} s is above the campaign maximum {MAX_DURATION_S:g} s "
                    "(docs/campaigns.md); split the horizon or use `auvtrack simulate`"
                )
            _check_grid(float(duration_s), self.dt_s, self.envelope_dt_s, "--duration")
            changes["duration_s"] = float(duration_s)
            ov["duration_s"] = float(duration_s)
        return dataclasses.replace(self, **changes, overrides=tuple(sorted(ov.items())))

    def canonical(self) -> dict[str, Any]:
        """Every resolved value as plain JSON data (what the hash covers)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name in ("source_text", "trajectory_path", "base_dir"):
                continue
            v = getattr(self, f.name)
            out[f.name] = _jsonable(v)
        return out

    def hash(self) -> str:
        text = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def _jsonable(v):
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
    return v


def spec_from_dict(data: dict, where: str, *, base_dir: Path | None = None, source_text: str = "") -> CampaignSpec:
    """Build a ``CampaignSpec`` from parsed TOML (strict: unknown keys rejected with the allowed list)."""
    base_dir = base_dir or Path.cwd()
    digests: dict[str, str] = {}
    top = TableReader(data, where)

    tc = top.table("campaign")
    name = tc.str("name")
    description = tc.str("description", "")
    runs = tc.int("runs", lo=1, hi=MAX_RUNS)
    master_seed = tc.int("master_seed", lo=0, hi=2**63 - 1)
    tc.finish()

    ts = top.table("scenario")
    trajectory = ts.str("trajectory", "paper-helix")
    trajectory_path = None
    from ..planning import builtin_scenarios

    if trajectory not in builtin_scenarios():
        trajectory_path = (base_dir / trajectory).resolve()
        if not trajectory_path.is_file():
            raise ConfigError(
                f"{ts.where}: key 'trajectory' = {trajectory!r} is neither a built-in scenario "
                f"({', '.join(builtin_scenarios())}) nor a scenario file"
            )
        digests["trajectory"] = hashlib.sha256(trajectory_path.read_bytes()).hexdigest()
    plan_mode = ts.str("plan_mode", None, choices=("paper", "consistent"))
    vehicle = ts.str("vehicle", "nps-auv-ii-paper")
    environment = ts.str("environment", "paper")
    plant = ts.str("plant", "paper", choices=("paper",))
    duration_s = ts.float("duration_s", positive=True, hi=MAX_DURATION_S, unit="s")
    dt_s = ts.float("dt_s", 0.01, positive=True, hi=1.0, unit="s")
    fin_limit_deg = ts.float("fin_limit_deg", 30.0, positive=True, hi=90.0, unit="deg")
    fin_rate = ts.float("fin_rate_limit_deg_s", 0.0, nonnegative=True, unit="deg/s")
    divergence_m = ts.float("divergence_m", 100.0, positive=True, unit="m")
    ts.finish()

    raw_ctrl = top.raw("controller")
    if not isinstance(raw_ctrl, list) or not raw_ctrl:
        raise ConfigError(f"{where}: 'controller' must be one or more [[controller]] tables")
    controllers = []
    for i, item in enumerate(raw_ctrl):
        t = TableReader(item, f"{where} [[controller]] #{i + 1}")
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
        controllers.append(ControllerSpec(name=cname, kind=kind, gains=gains, gains_path=gpath))
    names = [c.name for c in controllers]
    if len(set(names)) != len(names):
        raise ConfigError(f"{where}: controller names must be unique, got {names}")

    sample = top.table("sample", None)
    tp = sample.table("parameter_error", None)
    parameter_fraction = _distribution(
        tp, "fraction", 0.10, lo=0.0, hi=0.9, unit="(relative)", allow=("fixed", "uniform")
    )
    parameter_signs = tp.str("signs", "random", choices=PARAMETER_SIGN_MODES)
    rigid_body_fraction = tp.float("rigid_body_fraction", 0.0, nonnegative=True, hi=0.5)
    tp.finish()
    ti = sample.table("initial_error", None)
    initial_position_m = _vec(ti, "position_m", (0.3, 0.3, 0.2), divergence_m, "m")
    initial_euler_deg = _vec(ti, "euler_deg", (2.0, 2.0, 2.0), 45.0, "deg")
    initial_linear_velocity_m_s = _vec(ti, "linear_velocity_m_s", (0.1, 0.01, 1e-3), 1.0, "m/s")
    initial_angular_velocity_rad_s = _vec(ti, "angular_velocity_rad_s", (0.0, 0.0, 0.0), 0.5, "rad/s")
    initial_signs = ti.str("signs", "plus", choices=INITIAL_SIGN_MODES)
    initial_scale = _distribution(ti, "scale", 1.0, lo=0.0, hi=10.0, unit="(factor)", allow=("fixed", "uniform"))
    ti.finish()
    tcur = sample.table("current", None)
    current_speed = _distribution(tcur, "speed_m_s", 0.0, lo=0.0, hi=2.0, unit="m/s")
    current_dir = _distribution(tcur, "direction_deg", 0.0, lo=-360.0, hi=360.0, unit="deg")
    tcur.finish()
    ttr = sample.table("trajectory", None)
    traj_params = []
    for key in sorted(ttr.data):
        traj_params.append(
            (key, _distribution(ttr, key, ..., lo=-1e6, hi=1e6, unit="(curve units)", allow=("fixed", "choice")))
        )
    ttr.finish()
    sample.finish()

    tm = top.table("metrics", None)
    keep_raw = tm.raw("keep", list(METRICS))
    if not isinstance(keep_raw, list) or any(not isinstance(k, str) for k in keep_raw):
        raise ConfigError(f"{tm.where}: key 'keep' must be a list of metric names, got {keep_raw!r}")
    for k in keep_raw:
        if k not in METRICS:
            raise ConfigError(f"{tm.where}: key 'keep' names unknown metric {k!r}; allowed: {', '.join(METRICS)}")
    keep = tuple(m for m in METRICS if m in keep_raw or m in REQUIRED_METRICS)
    settle_position_m = tm.float("settle_position_m", 0.05, positive=True, unit="m")
    envelope_dt_s = tm.float("envelope_dt_s", 1.0, positive=True, unit="s")
    worst_runs = tm.int("worst_runs", 5, lo=0, hi=1000)
    tm.finish()
    top.finish()

    if envelope_dt_s < dt_s or abs(envelope_dt_s / dt_s - round(envelope_dt_s / dt_s)) > 1e-9:
        raise ConfigError(
            f"{where} [metrics]: key 'envelope_dt_s' = {envelope_dt_s} must be a whole multiple of dt_s = {dt_s}"
        )
    _check_grid(duration_s, dt_s, envelope_dt_s, f"{where} [scenario]: key 'duration_s'")
    n_refs = 1
    for _, d in traj_params:
        n_refs *= len(d.values)
    if n_refs > MAX_REFERENCES:
        raise ConfigError(
            f"{where} [sample.trajectory]: {n_refs} distinct trajectories; at most "
            f"{MAX_REFERENCES} (each is planned once, ~1 s per 300 s reference)"
        )
    return CampaignSpec(
        name=name,
        description=description,
        runs=runs,
        master_seed=master_seed,
        trajectory=trajectory,
        trajectory_path=trajectory_path,
        plan_mode=plan_mode,
        vehicle=vehicle,
        environment=environment,
        plant=plant,
        duration_s=duration_s,
        dt_s=dt_s,
        fin_limit_deg=fin_limit_deg,
        fin_rate_limit_deg_s=fin_rate,
        divergence_m=divergence_m,
        controllers=tuple(controllers),
        parameter_fraction=parameter_fraction,
        parameter_signs=parameter_signs,
        rigid_body_fraction=rigid_body_fraction,
        initial_position_m=initial_position_m,
        initial_euler_deg=initial_euler_deg,
        initial_linear_velocity_m_s=initial_linear_velocity_m_s,
        initial_angular_velocity_rad_s=initial_angular_velocity_rad_s,
        initial_signs=initial_signs,
        initial_scale=initial_scale,
        current_speed_m_s=current_speed,
        current_direction_deg=current_dir,
        trajectory_parameters=tuple(traj_params),
        keep=keep,
        settle_position_m=settle_position_m,
        envelope_dt_s=envelope_dt_s,
        worst_runs=worst_runs,
        source_text=source_text,
        file_digests=tuple(sorted(digests.items())),
        overrides=(),
        base_dir=str(base_dir),
    )


def load_campaign_spec(path: str | Path) -> CampaignSpec:
    """Read and check a campaign TOML file (relative paths inside it are relative to the file)."""
    path = Path(path)
    data = read_toml(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read: {exc}") from None
    return spec_from_dict(data, str(path), base_dir=path.resolve().parent, source_text=text)


def spec_from_manifest(manifest: dict, where: str) -> CampaignSpec:
    """The spec a campaign directory was started with (its text, base directory and overrides)."""
    import tomllib

    if not isinstance(manifest, dict):
        raise ConfigError(f"{where}: not a campaign manifest (a JSON object), got a {type(manifest).__name__}")
    try:
        data = tomllib.loads(manifest["spec_text"])
        base = Path(manifest["spec_dir"])
        ov = dict(manifest.get("overrides", {}))
    except (KeyError, TypeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"{where}: the manifest does not hold a readable spec ({exc})") from None
    spec = spec_from_dict(data, f"{where} (spec)", base_dir=base, source_text=manifest["spec_text"])
    spec = spec.with_overrides(runs=ov.get("runs"), duration_s=ov.get("duration_s"), controllers=ov.get("controllers"))
    if spec.hash() != manifest.get("spec_hash"):
        raise ConfigError(
            f"{where}: the spec no longer hashes to the manifest's {str(manifest.get('spec_hash'))[:12]} "
            "(a scenario or gains file it names has changed); restore it to rerun"
        )
    return spec


def package_version() -> str:
    return __version__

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
from ..control.names import CONTROLLER_NAMES
from ..errors import ConfigError
from ._spec_path import check_batch_controllers, check_path_campaign, is_path_campaign
from ._spec_tables import (
    CONTROLLER_KINDS,
    CURRENT_MODELS,
    INITIAL_SIGN_MODES,
    MAX_DURATION_S,
    MAX_REFERENCES,
    MAX_RUNS,
    METRICS,
    PARAMETER_SIGN_MODES,
    PLANTS,
    REQUIRED_METRICS,
    ControllerSpec,
    Distribution,
    _check_grid,
    _jsonable,
    read_controllers,
    read_metrics,
    read_sample,
    read_scenario,
)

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
    "PLANTS",
    "CURRENT_MODELS",
]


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
    design_vehicle: str = ""
    design_environment: str = ""
    initial_scale_to_vehicle: bool = False
    path_following: bool = False
    current_model: str = "constant"
    current_time_constants_s: tuple[float, float] = (0.0, 0.0)
    current_noise: tuple[float, float] = (0.0, 0.0)
    current_speed_bounds_m_s: tuple[float, float] | None = None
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


def spec_from_dict(
    data: dict[str, Any], where: str, *, base_dir: Path | None = None, source_text: str = ""
) -> CampaignSpec:
    """Build a ``CampaignSpec`` from parsed TOML (strict: unknown keys rejected with the allowed list)."""
    base_dir = base_dir or Path.cwd()
    digests: dict[str, str] = {}
    top = TableReader(data, where)
    tc = top.table("campaign")
    head: dict[str, Any] = dict(
        name=tc.str("name"),
        description=tc.str("description", ""),
        runs=tc.int("runs", lo=1, hi=MAX_RUNS),
        master_seed=tc.int("master_seed", lo=0, hi=2**63 - 1),
    )
    tc.finish()
    scenario = read_scenario(top, base_dir, digests)
    controllers = read_controllers(top, where, base_dir, digests, scenario["plant"])
    sample = read_sample(top, scenario["divergence_m"], scenario["plant"])
    metrics = read_metrics(top)
    top.finish()
    path_following = is_path_campaign(scenario["trajectory_path"])
    if path_following:
        check_path_campaign(where, scenario, controllers, sample)
    else:
        check_batch_controllers(where, controllers)
    dt_s, envelope_dt_s = scenario["dt_s"], metrics["envelope_dt_s"]
    if envelope_dt_s < dt_s or abs(envelope_dt_s / dt_s - round(envelope_dt_s / dt_s)) > 1e-9:
        raise ConfigError(
            f"{where} [metrics]: key 'envelope_dt_s' = {envelope_dt_s} must be a whole multiple of dt_s = {dt_s}"
        )
    _check_grid(scenario["duration_s"], dt_s, envelope_dt_s, f"{where} [scenario]: key 'duration_s'")
    n_refs = 1
    for _, d in sample["trajectory_parameters"]:
        n_refs *= len(d.values)
    if n_refs > MAX_REFERENCES:
        raise ConfigError(
            f"{where} [sample.trajectory]: {n_refs} distinct trajectories; at most "
            f"{MAX_REFERENCES} (each is planned once, ~1 s per 300 s reference)"
        )
    return CampaignSpec(
        **head,
        **scenario,
        controllers=controllers,
        **sample,
        **metrics,
        path_following=path_following,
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


def spec_from_manifest(manifest: object, where: str) -> CampaignSpec:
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

"""Campaign spec checks of a path-following campaign (``campaign._pathrun``): what its runs can sample.

A spec whose trajectory is a path-following scenario file flies every controller through the baselines'
run functions, which fix some things the batch campaigns sample; the spec must agree with them (each
disagreement is a ConfigError naming the key and the value it must have).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import ConfigError

__all__ = ["PATH_CONTROLLER_KINDS", "is_path_campaign", "check_path_campaign", "check_batch_controllers"]

PATH_CONTROLLER_KINDS = ("constrained", "corrected", "pid-los", "alos3d", "nmpc")
"""Controllers a path-following campaign can fly (``alos3d`` and ``nmpc`` only there)."""


def is_path_campaign(trajectory_path: Path | None) -> bool:
    """Whether the trajectory is a path-following scenario file (a ``[path]`` table of waypoints)."""
    if trajectory_path is None:
        return False
    from ..analysis.path_following_run import is_path_following_scenario

    return bool(is_path_following_scenario(trajectory_path))


def _casadi_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("casadi") is not None


def check_path_campaign(where: str, scenario: dict[str, Any], controllers: tuple, sample: dict[str, Any]) -> None:
    """Refuse what a path-following campaign cannot do (module docstring)."""
    from ..simulation.path_following_scenario import load_path_following_scenario

    sc = load_path_following_scenario(scenario["trajectory_path"])
    pre = f"{where}: the trajectory {scenario['trajectory']!r} is a path-following scenario (waypoints)"
    if scenario["plant"] != "full" or scenario["vehicle"] != sc.vehicle.name:
        raise ConfigError(
            f'{pre}; it flies its own vehicle: set [scenario] plant = "full" and vehicle = "{sc.vehicle.name}"'
        )
    tracker_design = (sc.tracker or {}).get("design_vehicle")
    if tracker_design is not None and scenario["design_vehicle"] != tracker_design:
        raise ConfigError(
            f"{pre}; its trackers are designed on its [tracker] design_vehicle: set [scenario] "
            f'design_vehicle = "{tracker_design}"'
        )
    if abs(scenario["dt_s"] - sc.time_step) > 1e-12:
        raise ConfigError(f"{pre}; [scenario] dt_s must be the scenario's step {sc.time_step:g} s")
    tracker_dt = (sc.tracker or {}).get("dt_s", sc.time_step)
    if abs(float(tracker_dt) - sc.time_step) > 1e-12:
        raise ConfigError(f"{pre}; its [tracker] dt_s ({tracker_dt}) must equal its step {sc.time_step:g} s")
    pe = sample["parameter_fraction"]
    if (pe.kind, pe.values, sample["parameter_signs"], sample["rigid_body_fraction"]) != ("fixed", (0.1,), "plus", 0.0):
        raise ConfigError(
            f"{pre}; its controllers carry the run functions' own model errors (+10 % on every coefficient, "
            'Sec. IV): set [sample.parameter_error] fraction = 0.10, signs = "plus", rigid_body_fraction = 0'
        )
    if sample["current_model"] != "constant":
        raise ConfigError(
            f'{pre}; its current is the scenario\'s MSS model at the sampled speed and direction: [sample.current] model = "constant"'
        )
    if sample["trajectory_parameters"]:
        raise ConfigError(f"{pre}; [sample.trajectory] does not apply (the waypoints are the scenario's)")
    for c in controllers:
        if c.kind not in PATH_CONTROLLER_KINDS:
            raise ConfigError(
                f"{where} [[controller]] {c.name!r}: kind {c.kind!r} does not fly a path-following scenario; "
                f"choose {', '.join(PATH_CONTROLLER_KINDS)}"
            )
        if c.gains != "default":
            raise ConfigError(
                f"{where} [[controller]] {c.name!r}: a path-following campaign flies the scenario's own gains "
                '(its [controller] and the shipped defaults): gains = "default"'
            )
        if c.kind == "nmpc" and not _casadi_available():
            raise ConfigError(
                f"{where} [[controller]] {c.name!r}: nmpc needs CasADi (pip install casadi), which is not installed"
            )


def check_batch_controllers(where: str, controllers: tuple) -> None:
    """``alos3d`` and ``nmpc`` need a path-following scenario (they run one run at a time there)."""
    for c in controllers:
        if c.kind in ("alos3d", "nmpc"):
            raise ConfigError(
                f"{where} [[controller]] {c.name!r}: kind {c.kind!r} flies a path-following scenario only "
                "(a [scenario] trajectory with waypoints, e.g. examples/remus-alos3d.toml)"
            )

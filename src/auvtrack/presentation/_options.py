"""Click options shared by the subcommands, so that a flag means the same everywhere.

``--controller NAME`` takes a name of ``auvtrack.control.CONTROLLER_NAMES``; ``-q/--quiet`` prints
nothing but errors (and what ``--json`` asks for), in every subcommand that has it; ``--out DIR`` is a run's
output directory; ``--parameter-error/--parameter-signs/--seed`` the controller's model error.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from ..control.names import BACKSTEPPING_NAMES, CONTROLLER_NAMES
from ..errors import ConfigError

__all__ = ["controller_option", "quiet_option", "backstepping_only", "out_dir_option", "parameter_error_options"]


def controller_option(*, multiple: bool, default=None, what: str = "Controller", extra: tuple[str, ...] = ()):
    """``--controller NAME`` (repeatable when ``multiple``), choices ``CONTROLLER_NAMES`` plus a command's ``extra``."""
    if multiple:
        help_ = (
            f"{what} to run; repeat for several (default: {', '.join(default or BACKSTEPPING_NAMES)}). "
            "printed = the paper's law as printed (unstable on every path, a straight level line included: linearised +0.45 1/s)."
        )
        if "constrained" in extra:
            help_ += (
                " constrained: the actuator-aware law (full plant only, runs alone; docs/controller.md section 10)."
            )
    else:
        help_ = f"{what} (printed = the paper's law as printed; unstable on every path, a straight level line included: linearised +0.45 1/s)."
    return click.option(
        "--controller",
        "controllers" if multiple else "controller",
        type=click.Choice(CONTROLLER_NAMES + extra),
        multiple=multiple,
        default=() if multiple else default,
        show_default=not multiple,
        help=help_,
    )


def out_dir_option(help_: str) -> Callable[[Any], Any]:
    """``--out DIR`` (required; a directory, passed as the Path ``out_dir``)."""
    return click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path), help=help_)


def parameter_error_options(f: Any) -> Any:
    """``--parameter-error PCT``, ``--parameter-signs {plus,minus,random}``, ``--seed N``: the controller's model
    error (``auvtrack.control.ParameterError``), the same in every run command."""
    f = click.option(
        "--seed", type=click.IntRange(min=0), default=None, help="Seed of the random parameter-error signs."
    )(f)
    f = click.option(
        "--parameter-signs",
        type=click.Choice(["plus", "minus", "random"]),
        default="plus",
        show_default=True,
        help="Sign of the parameter errors (random: per coefficient, --seed).",
    )(f)
    return click.option(
        "--parameter-error",
        type=float,
        default=10.0,
        show_default=True,
        help="Controller's hydrodynamic-coefficient error [%].",
    )(f)


def quiet_option():
    return click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors (and what --json asks for).")


def backstepping_only(names, command: str) -> list[str]:
    """The names, refusing those this command cannot run yet (the PID/LOS baseline runs in campaigns)."""
    names = list(dict.fromkeys(names))  # repeated names run once
    other = [n for n in names if n not in BACKSTEPPING_NAMES]
    if other:
        raise ConfigError(
            f"--controller {other[0]}: `auvtrack {command}` runs the backstepping laws "
            f"({', '.join(BACKSTEPPING_NAMES)}); the {other[0]} baseline runs in `auvtrack campaign`"
        )
    return names

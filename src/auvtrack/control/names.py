"""The one vocabulary of controller names, used by the CLI, the API, campaign specs and results.

``printed``
    The backstepping law of Sec. III exactly as printed (it diverges on curved paths; docs/errata.md).
``corrected``
    The same law with the sign of the ``z_v`` cross term of eq. (48) reversed.
``pid-los``
    The PID / line-of-sight baseline (control/pid_los.py).

>>> CONTROLLER_NAMES
('printed', 'corrected', 'pid-los')
>>> check_controller_name("corrected")
'corrected'
"""

from __future__ import annotations

from ..errors import ConfigError

CONTROLLER_NAMES: tuple[str, ...] = ("printed", "corrected", "pid-los")
"""Every controller name auvtrack accepts, in the order it lists them."""

BACKSTEPPING_NAMES: tuple[str, ...] = ("printed", "corrected")
"""The names that select a variant of the backstepping law (``control.VARIANTS`` keys)."""


def check_controller_name(name: str) -> str:
    """Return ``name`` if it is one of ``CONTROLLER_NAMES``, else raise ConfigError naming the choices."""
    if name not in CONTROLLER_NAMES:
        raise ConfigError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLER_NAMES)}")
    return name

"""The controller's own parameter set: the plant's vehicle with deliberate modelling errors.

Sec. IV: "we introduced errors of the order of 10 % in all of the hydrodynamic parameters used
in the control law".  The sign is not stated; the default multiplies every hydrodynamic
coefficient of model (6) by 1.10.  Options: any size, all minus, or a seeded random sign per
coefficient.  Rigid-body data (mass, moments of inertia) are perturbed separately (default 0 %).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..vehicles import PAPER_MODEL_COEFFICIENTS, Vehicle

__all__ = ["scale_vehicle", "ParameterError", "perturb_vehicle", "SIGN_MODES"]

SIGN_MODES = ("plus", "minus", "random")


@dataclass(frozen=True, slots=True, kw_only=True)
class ParameterError:
    """How the controller's parameters differ from the plant's.

    Attributes
    ----------
    hydro_fraction : float
        Relative size of the hydrodynamic-coefficient error (0.10 = 10 %), >= 0.
    signs : {"plus", "minus", "random"}
        ``plus``: every coefficient times (1 + hydro_fraction) (default); ``minus``: times
        (1 - hydro_fraction); ``random``: a seeded random sign per coefficient.
    seed : int or None
        Seed of the random signs (required for ``random``).
    rigid_body_fraction : float
        Relative error of mass and moments of inertia (same sign rule, own draw), default 0.
    coefficients : tuple of str
        Which coefficients are perturbed (default: all of model (6)).
    """

    hydro_fraction: float = 0.10
    signs: str = "plus"
    seed: int | None = None
    rigid_body_fraction: float = 0.0
    coefficients: tuple[str, ...] = PAPER_MODEL_COEFFICIENTS

    def __post_init__(self) -> None:
        if not (np.isfinite(self.hydro_fraction) and 0.0 <= self.hydro_fraction < 1.0):
            raise ConfigError(f"hydro_fraction must be in [0, 1), got {self.hydro_fraction!r} (0.10 = 10 %)")
        if not (np.isfinite(self.rigid_body_fraction) and 0.0 <= self.rigid_body_fraction < 1.0):
            raise ConfigError(f"rigid_body_fraction must be in [0, 1), got {self.rigid_body_fraction!r}")
        if self.signs not in SIGN_MODES:
            raise ConfigError(f"signs must be one of {', '.join(SIGN_MODES)}, got {self.signs!r}")
        if self.signs == "random" and self.seed is None:
            raise ConfigError("signs='random' needs an integer seed for reproducibility")

    def factors(self, n: int, stream: int) -> np.ndarray:
        """(n,) multiplicative factors; ``stream`` separates the hydro (0) and rigid-body (1) draws."""
        frac = self.hydro_fraction if stream == 0 else self.rigid_body_fraction
        if self.signs == "plus":
            s = np.ones(n)
        elif self.signs == "minus":
            s = -np.ones(n)
        else:
            rng = np.random.default_rng([int(self.seed or 0), stream])
            s = rng.choice([-1.0, 1.0], size=n)
        return 1.0 + frac * s


def perturb_vehicle(vehicle: Vehicle, error: ParameterError | None = None) -> Vehicle:
    """The controller's vehicle: ``vehicle`` with the coefficient errors of ``error``.

    Parameters
    ----------
    vehicle : Vehicle
        The plant's vehicle (truth).
    error : ParameterError, optional
        Default: +10 % on every hydrodynamic coefficient of model (6), rigid body exact.

    Returns
    -------
    Vehicle (a new frozen object; ``vehicle`` is unchanged).
    """
    error = ParameterError() if error is None else error
    vehicle.require(error.coefficients, "controller")
    f = error.factors(len(error.coefficients), 0)
    fr = error.factors(4, 1) if error.rigid_body_fraction else None
    return scale_vehicle(vehicle, error.coefficients, f, fr)


def scale_vehicle(vehicle: Vehicle, coefficients: Any, hydro_factors: Any, rigid_factors: Any = None) -> Vehicle:
    """The controller's vehicle: each coefficient in ``coefficients`` times its factor, and optionally
    mass, Ix, Iy, Iz times ``rigid_factors`` (4,).  Used by ``perturb_vehicle`` and the campaigns."""
    new = vehicle.with_hydro(**{name: vehicle.hydro[name] * fi for name, fi in zip(coefficients, hydro_factors)})
    if rigid_factors is not None:
        rb = vehicle.rigid_body
        fr = rigid_factors
        rb = dataclasses.replace(
            rb,
            mass_kg=rb.mass_kg * fr[0],
            Ix_kg_m2=rb.Ix_kg_m2 * fr[1],
            Iy_kg_m2=rb.Iy_kg_m2 * fr[2],
            Iz_kg_m2=rb.Iz_kg_m2 * fr[3],
        )
        new = dataclasses.replace(new, rigid_body=rb)
    return dataclasses.replace(new, name=f"{vehicle.name} (controller model)")

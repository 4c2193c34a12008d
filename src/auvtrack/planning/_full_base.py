"""What the full-plant planner (``planning._full``) needs from a model family: the ``FullPlant`` protocol.

One code path plans the trim of every full plant (``plant="full"``); a model family contributes only
what differs between plants: how the six trim unknowns (phi, theta, psi_0 - chi_0 and three inputs)
become a state and inputs, the plant's own right-hand side, the model-(6) feedforward columns and the
actuator envelope.  The families: ``npsauv`` (``planning._full_npsauv``, MSS ``npsauv.m``) and
``fossen-matrix`` (``planning._full_fossen``, MSS ``remus100.m``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..models.kinematics import J1_rows, J2_inverse_apply

__all__ = ["RIGID_BODY_GROUPS", "Envelope", "FullPlant", "trim_kinematics"]

RIGID_BODY_GROUPS = {
    "2": slice(6, 9),
    "4": slice(9, 12),
    "X": slice(0, 1),
    "Y": slice(1, 2),
    "Z": slice(2, 3),
    "K": slice(3, 4),
    "M": slice(4, 5),
    "N": slice(5, 6),
}
"""The residual groups every full plant shares (state order u v w p q r x y z phi theta psi): position (2) and
attitude (4) kinematics, the six force/moment equations (surge X ... yaw N)."""


@dataclass(frozen=True)
class Envelope:
    """The actuator quantities of a planned reference, with their names and limits (SI, rad, rpm).

    ``fins`` (N, k) signed fin angles (states and commands), ``rates`` (N, m) signed fin-state rates (None:
    the plant has no fin states and the rates are those of the fin commands, ``fins``), ``shaft`` (N,)
    |shaft speed| [rpm]; ``fin_rate_limit`` <= 0 means none.
    """

    fins: np.ndarray
    fin_names: tuple[str, ...]
    fin_limit: float
    rates: np.ndarray | None
    rate_names: tuple[str, ...]
    fin_rate_limit: float
    shaft: np.ndarray
    shaft_name: str
    shaft_limit: float


class FullPlant(Protocol):
    """A full plant as the trim planner sees it (one instance per vehicle and water)."""

    name: str
    """The plant in messages, e.g. ``"the full REMUS 100 (remus100.m)"``."""
    n_state: int
    input_labels: tuple[str, ...]
    csv_input_labels: tuple[str, ...]
    """Names of the inputs as CSV columns of ``auvtrack plan`` (``..._cmd``)."""
    residual_groups: dict[str, slice]
    """Key of ``PlanReport.residuals`` -> columns of the state derivative it covers."""

    def current_ned(self) -> np.ndarray:
        """(3,) constant NED current the plant flies in [m/s]."""
        ...

    def trim_point(
        self, y: np.ndarray, V0: np.ndarray, c0: np.ndarray, chi0: float, omega: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """State (n_state,) and inputs of the trim unknowns ``y`` (6,) on the screw curve (V0, c0, omega)."""
        ...

    def with_inputs(self, x12: np.ndarray, yu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State and inputs of the rigid-body state ``x12`` with the three input unknowns ``yu`` (the last three of
        the trim unknowns; actuator states, where the plant has them, equal to the commands)."""
        ...

    def trim_guess(self, U: float, gamma0: float) -> np.ndarray:
        """A starting point (6,) of the trim solve at speed U [m/s] and flight-path angle gamma0 [rad]."""
        ...

    def trim_forces(self, x: np.ndarray, ui: np.ndarray) -> np.ndarray:
        """The six force/moment equations (nu_dot, (6,)) at (x, ui), actuator limits lifted."""
        ...

    def rhs_rows(self, X: np.ndarray, UI: np.ndarray) -> tuple[np.ndarray, int]:
        """The plant's own x_dot on each row (actuator limits as the plant has them); first bad row or -1."""
        ...

    def undefined_message(self, t: float, x: np.ndarray, ui: np.ndarray) -> str:
        """Why the plant's right-hand side is not defined at this sample (for a ``PlanningError``)."""
        ...

    def paper_feedforward(self, X: np.ndarray, UI: np.ndarray) -> np.ndarray:
        """(N, 4) ``[T, delta_r, delta_s, delta_b]`` in model (6)'s inputs (the design model's convention)."""
        ...

    def envelope(self, X: np.ndarray, Xd: np.ndarray, UI: np.ndarray) -> Envelope:
        """The actuator quantities of the samples and the vehicle's limits."""
        ...


def trim_kinematics(
    phi: float, theta: float, dpsi: float, V0: np.ndarray, c0: np.ndarray, chi0: float, omega: float
) -> np.ndarray:
    """(12,) rigid-body state of a screw-curve trim at t = 0: nu_1 = J1(eta_2)^T c'(0) (2), nu_2 = J2^-1 (0, 0, omega)
    (4), position c(0), heading psi_0 = chi_0 + dpsi; the same for every plant."""
    psi = chi0 + dpsi
    R = np.array(J1_rows(phi, theta, psi))
    x = np.zeros(12)
    x[0:3] = R.T @ V0
    x[3:6] = J2_inverse_apply(phi, theta, 0.0, 0.0, omega)
    x[6:9] = c0
    x[9:12] = (phi, theta, psi)
    return x

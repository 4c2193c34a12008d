"""Simulation results: a frozen, labelled object with a status and a message (python-control style)."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..models.kinematics import wrap_angle

__all__ = ["Status", "SimulationResult"]


class Status(enum.Enum):
    """How a run ended.  The value is the stable string used in files; ``code`` is the kernel code."""

    OK = "ok"
    DIVERGED = "diverged"
    SINGULAR_ATTITUDE = "singular_attitude"
    SURGE_TOO_LOW = "surge_too_low"
    NONFINITE = "nonfinite"

    @property
    def code(self) -> int:
        return _CODES[self]

    @classmethod
    def from_code(cls, code: int) -> Status:
        return _FROM_CODE[int(code)]


_CODES = {Status.OK: 0, Status.DIVERGED: 1, Status.SINGULAR_ATTITUDE: 2, Status.SURGE_TOO_LOW: 3, Status.NONFINITE: 4}
_FROM_CODE = {v: k for k, v in _CODES.items()}


def _ro(a):
    if a is None:
        return None
    a = np.asarray(a)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, slots=True, kw_only=True)
class SimulationResult:
    """One simulated run.

    Attributes
    ----------
    status : Status
    message : str
        Empty when ``status`` is OK, otherwise what happened, when, and what to try.
    t : (N,) array [s]
    x : (N, n_x) array
        States in ``state_labels`` order.
    u : (N, n_u) array
        Inputs applied on [t_k, t_k+1) (after saturation); the last row is the control
        evaluated at the final sample (logged, not applied).
    u_cmd : (N, n_u) array or None
        Commands before saturation (closed loop only).
    lyapunov : (N,) array or None
        V3 of eq. (45) along the run (backstepping only).
    reference : (N, 12) array or None
        Reference state sampled on ``t``.
    state_labels, input_labels : tuple of str
    stats : mapping
        Counters (steps, saturation counts, wall time ...).
    metadata : mapping
        Vehicle, plant, dt, seed, package version ...
    """

    status: Status
    message: str
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    state_labels: tuple[str, ...]
    input_labels: tuple[str, ...]
    u_cmd: np.ndarray | None = None
    lyapunov: np.ndarray | None = None
    reference: np.ndarray | None = None
    stats: Mapping[str, Any] = field(default_factory=dict)
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        n = len(self.t)
        if self.x.shape != (n, len(self.state_labels)):
            raise ValueError(f"x has shape {self.x.shape}, expected ({n}, {len(self.state_labels)})")
        if self.u.shape != (n, len(self.input_labels)):
            raise ValueError(f"u has shape {self.u.shape}, expected ({n}, {len(self.input_labels)})")
        for name in ("u_cmd", "lyapunov", "reference"):
            a = getattr(self, name)
            if a is not None and a.shape[0] != n:
                raise ValueError(f"{name} has {a.shape[0]} rows, expected {n}")
        for name in ("t", "x", "u", "u_cmd", "lyapunov", "reference"):
            object.__setattr__(self, name, _ro(getattr(self, name)))

    @property
    def ok(self) -> bool:
        """True when the run finished its horizon without a failure."""
        return self.status is Status.OK

    def signal(self, name: str) -> np.ndarray:
        """One signal by label: ``t``, a state, an input, ``<state>_ref``, ``<input>_cmd`` or ``V3``."""
        if name == "t":
            return self.t
        if name in self.state_labels:
            return self.x[:, self.state_labels.index(name)]
        if name in self.input_labels:
            return self.u[:, self.input_labels.index(name)]
        if name.endswith("_ref") and self.reference is not None and name[:-4] in self.state_labels[:12]:
            return self.reference[:, self.state_labels.index(name[:-4])]
        if name.endswith("_cmd") and self.u_cmd is not None and name[:-4] in self.input_labels:
            return self.u_cmd[:, self.input_labels.index(name[:-4])]
        if name == "V3" and self.lyapunov is not None:
            return self.lyapunov
        raise KeyError(f"no signal '{name}'; available: {', '.join(self.signal_names())}")

    def _state_columns(self) -> list[str]:
        """State labels in the file order (``FILE_STATE_ORDER`` first, then any further states)."""
        from ..models.paper import FILE_STATE_ORDER

        first = [s for s in FILE_STATE_ORDER if s in self.state_labels]
        return first + [s for s in self.state_labels if s not in first]

    def signal_names(self) -> list[str]:
        """``t`` and every signal, in the column order of a run's time series file (and of ``plan``'s CSV)."""
        states = self._state_columns()
        names = ["t", *states]
        if self.reference is not None:
            names += [f"{s}_ref" for s in states if s in self.state_labels[:12]]
        names += list(self.input_labels)
        if self.u_cmd is not None:
            names += [f"{s}_cmd" for s in self.input_labels]
        if self.lyapunov is not None:
            names.append("V3")
        return names

    def errors(self) -> np.ndarray:
        """(N, 12) tracking errors x - x_R (eq. (8)); psi error wrapped to [-pi, pi)."""
        if self.reference is None:
            raise ValueError("this result has no reference")
        e = self.x[:, :12] - self.reference
        e[:, 11] = wrap_angle(e[:, 11])
        return e

    def to_dataframe(self):
        """pandas DataFrame with columns ``signal_names()`` (pandas imported lazily).

        ``t``, the states (``x, y, z, phi, theta, psi, u, v, w, p, q, r``, then any further states of the
        plant), ``<state>_ref``, the inputs, ``<input>_cmd`` and ``V3``: the names and order of a run's
        time series file (``auvtrack.analysis.reproduction.TIMESERIES_COLUMNS``) and of ``auvtrack plan``'s CSV.
        """
        import pandas as pd

        return pd.DataFrame({name: self.signal(name) for name in self.signal_names()})

    def plot(self, **options):
        """Plot the run and return the matplotlib Figure (``auvtrack.presentation.result_plot``, imported lazily)."""
        from ..presentation.result_plot import plot_result

        return plot_result(self, **options)

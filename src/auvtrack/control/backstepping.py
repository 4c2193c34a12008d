"""Backstepping trajectory-tracking law of Repoulias & Papadopoulos, Sec. III: Python API and controller.

The law itself is written once, in ``auvtrack.control.backstepping_law`` (plain functions that
numba compiles into the simulation loops).  This module runs the same source as Python and
exposes its intermediate quantities for analysis and tests (``virtual_controls()``,
``alpha_dots()``, ``controller_model_rates()``, ``backstepping_law()``), and defines the
frozen ``BacksteppingController`` that binds the controller's own parameter set (see
``auvtrack.control.perturb``) and gains (``auvtrack.control.gains``).  The truly
independent transcription of the printed law lives in ``tests/reference``.

Equations: inputs (13)-(15), auxiliary controls (28), (47), (48), virtual controls (18)-(23),
(32)-(35), Lyapunov function (45).  Printed typos corrected as listed in ``docs/errata.md`` section 0.

Variants: ``"printed"`` (0) is the law as printed; ``"corrected"`` (1) reverses the sign of
the z_v cross term of the yaw law (48) (``+ a_v u z_v``); see ``docs/controller.md`` for the
evidence.  The virtual controls are identical in both variants.  Euler-angle errors are used as
they are (as printed) unless ``gains.wrap_angles`` is set: then they are wrapped into [-pi, pi)
(an option of either variant, default off for both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import ConfigError, ControlError
from ..models.paper import PaperParams, paper_params
from ..vehicles import Environment, Vehicle, default_vehicle, load_environment, load_vehicle
from .backstepping_law import COMPLEX_STEP, _virtual_controls_at, backstepping_control, design_model_rates
from .gains import BacksteppingGains, BacksteppingGainsRecord, gains_record, load_gains

__all__ = [
    "VARIANTS",
    "variant_code",
    "virtual_controls",
    "controller_model_rates",
    "alpha_dots",
    "backstepping_law",
    "lyapunov_v3",
    "BacksteppingController",
]

VARIANTS: dict[str, int] = {"printed": 0, "corrected": 1}
"""Variant names -> kernel codes.  ``printed`` is the faithful law."""

_VC_KEYS = (
    "alpha_u",
    "alpha_v",
    "alpha_w",
    "alpha_p",
    "alpha_q",
    "alpha_r",
    "z_p",
    "alpha_q1",
    "alpha_r1",
    "alpha_q2",
    "alpha_r2",
)


def variant_code(variant: str | int) -> int:
    """Kernel code of a variant name (``"printed"`` -> 0, ``"corrected"`` -> 1)."""
    if isinstance(variant, (int, np.integer)) and not isinstance(variant, bool):
        if int(variant) in VARIANTS.values():
            return int(variant)
    elif variant in VARIANTS:
        return VARIANTS[variant]
    raise ConfigError(f"unknown controller variant {variant!r}; choose one of {', '.join(VARIANTS)}")


def virtual_controls(
    x: Any, ref: Any, cparams: PaperParams, gains: BacksteppingGainsRecord, variant: int = 0
) -> dict[str, Any]:
    """Virtual controls and error variables, eqs. (18)-(23), (32)-(35) and Step 3 (float or complex).

    Returns
    -------
    dict with ``alpha_u, alpha_v, alpha_w, alpha_p, alpha_q, alpha_r`` [m/s, rad/s],
    ``alpha_q1, alpha_r1, alpha_q2, alpha_r2`` and errors ``eta1e (3,), eta2e (3,), nu_e (6,),
    z_u, z_v, z_w, z_p, z_q, z_r``.
    """
    x = np.asarray(x)
    ref = np.asarray(ref)
    out = _virtual_controls_at(x, ref, cparams, gains, variant)
    vc: dict[str, Any] = dict(zip(_VC_KEYS, out[:11]))
    e = x - ref
    vc.update(eta1e=e[6:9], eta2e=np.array(out[11:14]), nu_e=e[0:6])
    vc.update(
        z_u=e[0] - vc["alpha_u"],
        z_v=e[1] - vc["alpha_v"],
        z_w=e[2] - vc["alpha_w"],
        z_q=e[4] - vc["alpha_q"],
        z_r=e[5] - vc["alpha_r"],
    )
    return vc


def controller_model_rates(x: Any, cparams: PaperParams) -> np.ndarray:
    """x_dot of the controller's model (6b)-(6d), (2), (4), with u_dot, q_dot, r_dot set to 0.

    Returns
    -------
    (12,) ndarray.  Entries 0, 4, 5 (u_dot, q_dot, r_dot) are 0: the alphas do not depend on q, r
    through their rates, and u_dot = tau_u is supplied separately.
    """
    vdot, wdot, pdot, xdot, ydot, zdot, phidot, thetadot, psidot = design_model_rates(np.asarray(x, float), cparams)
    out = np.zeros(12)
    out[1:4] = vdot, wdot, pdot
    out[6:12] = xdot, ydot, zdot, phidot, thetadot, psidot
    return out


def alpha_dots(
    x: Any,
    ref: Any,
    ref_dot: Any,
    cparams: PaperParams,
    gains: BacksteppingGainsRecord,
    variant: int = 0,
    *,
    u_dot: float = 0.0,
    step: float = COMPLEX_STEP,
) -> dict[str, Any]:
    """Exact time derivatives of the virtual controls along the controller's model (complex step).

    ``d alpha / dt = Im alpha(x + i h x_dot, ref + i h ref_dot) / h``, h = 1e-30, with x_dot from
    ``controller_model_rates()`` and ``x_dot[0] = u_dot`` (the law uses u_dot = tau_u, (16a)).

    Returns
    -------
    dict with the same keys as ``virtual_controls()`` (scalars and arrays), each the time derivative.
    """
    xd = controller_model_rates(x, cparams)
    xd[0] = u_dot
    xc = np.asarray(x, dtype=complex) + 1j * step * xd
    rc = np.asarray(ref, dtype=complex) + 1j * step * np.asarray(ref_dot, dtype=float)
    vc = virtual_controls(xc, rc, cparams, gains, variant)
    return {k: np.imag(v) / step for k, v in vc.items()}


def lyapunov_v3(vc: dict[str, Any]) -> float:
    """V3 of eq. (45) from the dict of ``virtual_controls()``."""
    return float(
        0.5
        * (
            np.sum(np.real(vc["eta1e"]) ** 2)
            + np.sum(np.real(vc["eta2e"]) ** 2)
            + sum(float(np.real(vc[k])) ** 2 for k in ("z_p", "z_u", "z_v", "z_w", "z_q", "z_r"))
        )
    )


def backstepping_law(
    x: Any, ref: Any, ref_dot: Any, cparams: PaperParams, gains: BacksteppingGainsRecord, variant: int = 0
) -> tuple[np.ndarray, float]:
    """The control law (13)-(15) with (28), (47), (48): the kernel's source run as Python.

    Returns
    -------
    tau : (4,) ndarray
        Unsaturated ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad], delta_b = -delta_s;
        all NaN when |u| < min_surge or theta within the pitch margin of 90 deg.
    V3 : float
        Eq. (45); NaN in the same cases.
    """
    tau = np.empty(4)
    V3 = backstepping_control(
        np.asarray(x, dtype=float),
        np.asarray(ref, dtype=float),
        np.asarray(ref_dot, dtype=float),
        cparams,
        gains,
        variant,
        tau,
    )
    return tau, float(V3)


@dataclass(frozen=True, slots=True, kw_only=True)
class BacksteppingController:
    """The backstepping tracking controller bound to its own model parameters and gains.

    Parameters
    ----------
    vehicle : Vehicle
        The controller's own vehicle (e.g. ``perturb_vehicle(...)``: 10 % errors); default the
        nominal paper vehicle.
    environment : Environment
    gains : BacksteppingGains
        Default: the paper's (``control/data/paper_gains.toml``).
    variant : str
        ``"printed"`` or ``"corrected"``.
    """

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle(default_vehicle()))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    gains: BacksteppingGains = field(default_factory=load_gains)
    variant: str = "printed"
    cparams: PaperParams = field(init=False, repr=False)
    gains_record: BacksteppingGainsRecord = field(init=False, repr=False)
    variant_id: int = field(init=False)

    loop_kind: ClassVar[str] = "law"
    """Closed-loop kind of ``simulation.plants``: the law is compiled into the RK4 loop (``kernel_arguments()``)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "variant_id", variant_code(self.variant))
        object.__setattr__(self, "cparams", paper_params(self.vehicle, self.environment))
        object.__setattr__(self, "gains_record", gains_record(self.gains))

    @property
    def fin_limit_rad(self) -> float:
        return self.gains.fin_limit_rad

    def kernel_arguments(self) -> tuple[np.ndarray, PaperParams, BacksteppingGainsRecord, int]:
        """(controller state, cparams, gains record, variant) for the simulation loops (no state: one zero)."""
        return np.zeros(1), self.cparams, self.gains_record, self.variant_id

    def control(self, t: float, x: Any, ref: Any, ref_dot: Any, *, backend: str = "numba") -> tuple[np.ndarray, float]:
        """Unsaturated command and V3 at one instant.

        Parameters
        ----------
        t : float [s] (unused: the law is static in (x, ref, ref_dot))
        x, ref, ref_dot : (12,) array
        backend : {"numba", "numpy"}
            The compiled law or the same source run as Python.

        Returns
        -------
        tau : (4,) ndarray [N, rad, rad, rad], V3 : float

        Raises
        ------
        ControlError
            When the surge speed is below ``gains.min_surge_m_s`` or theta is too close to 90 deg.
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        ref = np.ascontiguousarray(ref, dtype=np.float64)
        ref_dot = np.ascontiguousarray(ref_dot, dtype=np.float64)
        if backend == "numba":
            from .kernels import backstepping_kernel

            tau = np.empty(4)
            V3 = backstepping_kernel(x, ref, ref_dot, self.cparams, self.gains_record, self.variant_id, tau)
        elif backend == "numpy":
            tau, V3 = backstepping_law(x, ref, ref_dot, self.cparams, self.gains_record, self.variant_id)
        else:
            raise ConfigError(f"unknown backend {backend!r}; choose 'numba' or 'numpy'")
        if not math.isfinite(V3):
            if not abs(x[0]) >= self.gains.min_surge_m_s:
                raise ControlError(
                    f"surge speed u = {x[0]:.4g} m/s is below min_surge_m_s = {self.gains.min_surge_m_s} m/s: "
                    "the law divides by u^2 in (14), (15); keep the vehicle moving or lower min_surge_m_s"
                )
            raise ControlError(
                f"pitch theta = {math.degrees(x[10]):.3f} deg is within {self.gains.pitch_margin_deg} deg of "
                "+/-90 deg, where J2^-1 in (18) is singular"
            )
        return tau, float(V3)

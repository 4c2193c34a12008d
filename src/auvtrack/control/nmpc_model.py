"""Prediction model of the NMPC controller: model (6) with shaft and fin servos, as CasADi expressions.

Symbolic (CasADi) form of :func:`auvtrack.models.paper.paper_rhs`, needed for the derivatives of the
multiple-shooting constraints: the model's own generic source evaluated on CasADi symbols;
``tests/unit/test_nmpc.py`` checks it against the numpy model (6) to 1e-10 at random states.  CasADi is imported by the caller (:mod:`auvtrack.control.nmpc`) and passed in
as ``ca``, so importing this module never needs CasADi.

Augmented state (:data:`NMPC_STATE_LABELS`, 15 entries): the 12 states of (6), then the fin and shaft
actuator states ``delta_r, delta_s`` [rad] and ``n_rel = n / n_max`` [-] (shaft speed scaled by its
limit).  Input (:data:`NMPC_INPUT_LABELS`): the commands ``n_rel_cmd, delta_r_cmd, delta_s_cmd``.
The bow planes are tied as in the paper (delta_b = -delta_s).

* Servos: first-order, ``delta_dot = (delta_cmd - delta) / T_fin``, ``n_dot = (n_cmd - n) / T_n``
  (npsauv.m, item 1 of ``models.npsauv``).
* Thrust: T = r2 Cd0 k^2 n |n| (npsauv.m propeller, ``models.npsauv.shaft_speed_from_thrust``:
  T = r2 Cd0 u^2 |prop| prop with prop = k n / u), n [rad/s].  With Cd0 = -X_uu of the model, the
  propeller balances the hull drag r2 X_uu u^2 at n = u / k for any Cd0.
* Disturbance: a constant acceleration ``d`` (6,) added to (u, v, w, p, q, r)_dot, estimated by the
  controller (offset-free MPC, Pannocchia & Rawlings, AIChE J. 49(2), 2003).
* Current (optional): ``d`` may carry N_C = 3 more entries, a constant NED current V_c estimated by
  the controller (:func:`with_current`); the model then uses it as the plant models do (model (6):
  hydrodynamic terms on nu_r = nu - J1^T V_c, :mod:`auvtrack.models.paper`; npsauv.m likewise).
"""

from __future__ import annotations

import functools
import math
import types
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

from ..models import paper as paper_module
from ..models.kinematics import J1_apply, J1_trig, J2_apply_trig
from ..models.npsauv_params import NpsAuvParams
from ..models.npsauv_terms import PROP_EPS, with_math
from ..models.paper import PaperParams, paper_body_rates

__all__ = [
    "NMPC_INPUT_LABELS",
    "NMPC_STATE_LABELS",
    "N_C",
    "N_D",
    "N_U",
    "N_X",
    "ActuatorModel",
    "augmented_rhs_symbolic",
    "current_estimate",
    "paper_rhs_symbolic",
    "thrust_from_shaft",
    "with_current",
]

NMPC_STATE_LABELS: tuple[str, ...] = (
    "u",
    "v",
    "w",
    "p",
    "q",
    "r",
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "delta_r",
    "delta_s",
    "n_rel",
)
NMPC_INPUT_LABELS: tuple[str, ...] = ("n_rel_cmd", "delta_r_cmd", "delta_s_cmd")
N_X = len(NMPC_STATE_LABELS)
N_U = len(NMPC_INPUT_LABELS)
N_D = 6
N_C = 3
"""Entries of the estimated constant NED current (V_c,x, V_c,y, V_c,z) appended to ``d`` (:func:`with_current`)."""


class ActuatorModel(NamedTuple):
    """Servo and propeller data of the prediction model (SI, rad/s for the shaft)."""

    fin_time_constant_s: float
    shaft_time_constant_s: float
    shaft_max_rad_s: float  # n_max [rad/s]
    thrust_per_rad2_s2: float  # r2 Cd0 k^2 [N s^2]: T = thrust_per_rad2_s2 n |n|


def thrust_from_shaft(n_rad_s: Any, act: ActuatorModel, fabs: Any = abs) -> Any:
    """Net propulsion force of (6a) from the shaft speed: T = r2 Cd0 k^2 n |n| (npsauv.m propeller)."""
    return act.thrust_per_rad2_s2 * n_rad_s * fabs(n_rad_s)


def paper_rhs_symbolic(ca: Any, x: Any, tau: Any, P: Mapping[str, Any], current: Any = None) -> Any:
    """x_dot of model (6) with kinematics (2)-(5), eqs. (6a)-(6f), as a CasADi expression.

    Not a transcription: the one source of (6), :func:`auvtrack.models.paper.paper_body_rates`, and of
    (3)-(5), :mod:`auvtrack.models.kinematics`, evaluated on CasADi symbols (they are generic, arithmetic
    only).  ``P`` maps the fields of :class:`~auvtrack.models.paper.PaperParams` to values
    (``PaperParams._asdict()``).  ``current``: None (``P``'s own current), or a symbolic NED current (3,)
    (the estimate, :func:`current_estimate`) that replaces it; (6) then always applies nu_c = J1^T V_c
    (:func:`_body_rates_with_current`) instead of testing the current against zero.
    """
    rec = PaperParams(**with_current(P, current))
    u, v, w, p, q, r = (x[i] for i in range(6))
    phi, theta, psi = x[9], x[10], x[11]
    cf, sf, ct, st = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta)
    R = J1_trig(cf, sf, ct, st, ca.cos(psi), ca.sin(psi))  # eq. (3)
    body_rates = paper_body_rates if current is None else _body_rates_with_current()
    body = body_rates(rec, u, v, w, p, q, r, R, ct, sf, st, tau[0], tau[1], tau[2], tau[3])[:6]  # (6a)-(6f)
    pos_dot = J1_apply(R, u, v, w)  # (2)
    eul_dot = J2_apply_trig(cf, sf, ct, st, p, q, r)  # (4), (5)
    return ca.vertcat(*body, *pos_dot, *eul_dot)


def current_estimate(d: Any) -> Any:
    """The estimated constant NED current ``d[N_D:N_D + 3]`` when the disturbance vector ``d`` carries one
    (``d.numel() > N_D``), else None."""
    return d[N_D : N_D + N_C] if d.numel() > N_D else None


def with_current(P: Mapping[str, Any], current: Any) -> dict[str, Any]:
    """``P`` with its constant NED current ``(Vc_x, Vc_y, Vc_z)`` replaced by ``current`` (3,) (CasADi symbols:
    parameters of the prediction), or a copy of ``P`` when ``current`` is None."""
    if current is None:
        return dict(P)
    return {**P, "Vc_x": current[0], "Vc_y": current[1], "Vc_z": current[2]}


@functools.cache
def _body_rates_with_current() -> Callable[..., Any]:
    """:func:`auvtrack.models.paper.paper_body_rates` (same code objects: one source) with
    :func:`~auvtrack.models.paper.has_current` bound to "yes": model (6) for a symbolic current, which the
    float test ``V_c != 0`` cannot take (the term nu_c = J1^T V_c is then always formed, as for any nonzero
    current)."""
    namespace = dict(vars(paper_module))
    namespace["has_current"] = _yes
    for name in ("_current_terms", "paper_body_rates"):
        f = getattr(paper_module, name)
        namespace[name] = types.FunctionType(f.__code__, namespace, f.__name__, f.__defaults__, f.__closure__)
    body_rates: Callable[..., Any] = namespace["paper_body_rates"]
    return body_rates


def _yes(P: Any) -> bool:
    return True


def augmented_rhs_symbolic(ca: Any, xa: Any, ua: Any, d: Any, P: Mapping[str, Any], act: ActuatorModel) -> Any:
    """x_dot (15,) of the prediction model: (6) driven by the servo states, plus the servos and ``d``
    (the acceleration disturbance d[:6], and the current d[6:9] if given: :func:`with_current`)."""
    n = xa[14] * act.shaft_max_rad_s
    tau = ca.vertcat(thrust_from_shaft(n, act, ca.fabs), xa[12], xa[13], -xa[13])
    f12 = paper_rhs_symbolic(ca, xa[:12], tau, P, current_estimate(d))
    servo = ca.vertcat(
        (ua[1] - xa[12]) / act.fin_time_constant_s,
        (ua[2] - xa[13]) / act.fin_time_constant_s,
        (ua[0] - xa[14]) / act.shaft_time_constant_s,
    )
    return ca.vertcat(f12[:6] + d[:N_D], f12[6:], servo)


def shaft_rad_s(rpm: float) -> float:
    """rpm -> rad/s."""
    return rpm * 2.0 * math.pi / 60.0


def npsauv_rhs_symbolic(ca: Any, x: Any, ui: Any, P: Mapping[str, Any]) -> Any:
    """x_dot (17,) of the full NPS AUV II (MSS npsauv.m) as a CasADi expression.

    Not a transcription: the term functions of :mod:`auvtrack.models.npsauv_terms` (items 1-7 of
    :mod:`auvtrack.models.npsauv`, the same code as the numba kernel ``npsauv_rhs_into``) evaluated on
    CasADi symbols, with ``sqrt``, ``fabs`` and ``sign`` bound to CasADi's
    (:func:`~auvtrack.models.npsauv_terms.with_math`); same sign variant and current handling.
    ``P`` maps the fields of :class:`~auvtrack.models.npsauv_params.NpsAuvParams` to values
    (``NpsAuvParams._asdict()``).  Two differences, both inactive while the commands stay within
    the actuator limits (which the NMPC enforces): the actuator states are not clipped (npsauv.m
    clips them to the limits), and the propeller-domain checks (u_r + 1e-10 = 0, Ct < -1) are not made.
    """
    rec = NpsAuvParams(**P)
    t = _symbolic_terms(ca)
    u, v, w, p, q, r = (x[i] for i in range(6))
    cf, sf, ct, st = ca.cos(x[9]), ca.sin(x[9]), ca.cos(x[10]), ca.sin(x[10])
    R = J1_trig(cf, sf, ct, st, ca.cos(x[11]), ca.sin(x[11]))  # eq. (3)
    uc, vc, wc = t["current_in_body"](R, rec)
    u_r, v_r, w_r = u - uc, v - vc, w - wc
    fins = (x[12], x[13], x[14], x[15])
    act_dot = t["actuator_rates"](ui, (*fins, x[16]), rec)  # (1)
    n_p = x[16] / 60.0 * 2.0 * math.pi
    ue = u_r + PROP_EPS
    Xprop, Ct = t["propeller_advance"](ue, n_p, rec)  # (2)
    eps = t["thrust_reduction"](Ct, n_p, ue, rec)
    tau_c = t["control_forces"](rec, u_r, v_r, w_r, p, q, r, fins, eps, Xprop)  # (3)
    Cy, Cz, Cm, Cn = t["crossflow_sums"](rec, v_r, w_r, q, r)  # (5)
    half_rho = rec.rho / 2.0
    g = t["restoring_forces"](rec, cf, sf, ct, st)  # (6)
    X_h, Y_h, Z_h = t["hydro_forces"](rec, u_r, v_r, w_r, p, q, r)  # (4)
    K_h, M_h, N_h = t["hydro_moments"](rec, u_r, v_r, w_r, p, q, r)
    tau = (
        tau_c[0] + X_h + 0.0 - g[0],
        tau_c[1] + Y_h + half_rho * -Cy - g[1],
        tau_c[2] + Z_h + half_rho * -Cz - g[2],
        tau_c[3] + K_h + 0.0 - g[3],
        tau_c[4] + M_h + half_rho * -Cm - g[4],
        tau_c[5] + N_h + half_rho * -Cn - g[5],
    )
    nu_dot = t["minv_apply"](rec, *tau)  # (7)
    dnc = (vc * r - wc * q, wc * p - uc * r, uc * q - vc * p)
    pos_dot = J1_apply(R, u, v, w)  # (2)
    eul_dot = J2_apply_trig(cf, sf, ct, st, p, q, r)  # (4), (5)
    return ca.vertcat(*(nu_dot[i] + dnc[i] for i in range(3)), *nu_dot[3:], *pos_dot, *eul_dot, *act_dot)


def _symbolic_terms(ca: Any) -> Mapping[str, Any]:
    """The full model's term functions with CasADi's sqrt, fabs and sign (cached per CasADi module)."""
    global _TERMS_CACHE
    if _TERMS_CACHE is None or _TERMS_CACHE[0] is not ca:
        _TERMS_CACHE = (ca, with_math(ca.sqrt, ca.fabs, ca.sign))
    return _TERMS_CACHE[1]


_TERMS_CACHE: tuple[Any, Mapping[str, Any]] | None = None

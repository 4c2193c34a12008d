"""Backstepping trajectory-tracking law of Repoulias & Papadopoulos, Sec. III (numpy twin + object).

This module is the pure-numpy twin of the numba kernel
``auvtrack.simulation._kernels.backstepping.backstepping_control()`` (tests: agreement to
1e-12), written in the paper's matrix form (J1, J2 of (3), (5)) rather than scalar by scalar,
and the frozen ``BacksteppingController`` that binds the controller's own parameter set
(see ``auvtrack.control.perturb``) and gains (``auvtrack.control.gains``).

Equations: inputs (13)-(15), auxiliary controls (28), (47), (48), virtual controls (18)-(23),
(32)-(35), Lyapunov function (45).  Printed typos corrected as listed in ``docs/errata.md`` section 0
(added-mass dots; (14) M_uv -> M_uw and fin moment r3 u^2 (M_ds - 2 M_db) delta_s with
delta_b = -delta_s; (15) N_qp -> N_pq).  The alpha-dots are exact (complex step along the
controller's own model, see ``alpha_dots()``).

Variants: ``"printed"`` (0) is the law as printed; ``"corrected"`` (1) reverses the sign of
the z_v cross term of the yaw law (48) (``+ a_v u z_v``); see ``docs/controller.md`` for the
evidence.  The virtual controls are identical in both variants.  Euler-angle errors are used as
they are (as printed) unless ``gains.wrap_angles`` is set: then they are wrapped into [-pi, pi)
(an option of either variant, default off for both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, ControlError
from ..models.paper import PaperParams, paper_params
from ..vehicles import Environment, Vehicle, load_environment, load_vehicle
from .gains import (G_CP, G_CQ, G_CR, G_CZQ1, G_CZQ3, G_CZR1, G_CZR3, G_CZU1, G_CZU3, G_K, G_K1, G_K2, G_K3,
                    G_WRAP_ANGLES, N_GAINS, BacksteppingGains, load_gains, pack_gains)

__all__ = [
    "VARIANTS",
    "variant_code",
    "virtual_controls",
    "alpha_dots",
    "backstepping_law",
    "lyapunov_v3",
    "BacksteppingController",
]

VARIANTS: dict[str, int] = {"printed": 0, "corrected": 1}
"""Variant names -> kernel codes.  ``printed`` is the faithful law."""

_H = 1e-30


def variant_code(variant: str | int) -> int:
    """Kernel code of a variant name (``"printed"`` -> 0, ``"corrected"`` -> 1)."""
    if isinstance(variant, (int, np.integer)) and not isinstance(variant, bool):
        if int(variant) in VARIANTS.values():
            return int(variant)
    elif variant in VARIANTS:
        return VARIANTS[variant]
    raise ConfigError(f"unknown controller variant {variant!r}; choose one of {', '.join(VARIANTS)}")


def _wrap(a, on):
    """a wrapped into [-pi, pi) when ``on`` (the gains' ``wrap_angles`` option), else a unchanged."""
    if not on:
        return a
    return a - 2.0 * np.pi * np.floor((np.real(a) + np.pi) / (2.0 * np.pi))


def _J1(eta2):
    """J1(eta2) of eq. (3), complex-step safe."""
    phi, theta, psi = eta2
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    return np.array([
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ])


def _J2(eta2):
    """J2(eta2) of eq. (5), complex-step safe."""
    phi, theta, _ = eta2
    cf, sf, ct, tt = np.cos(phi), np.sin(phi), np.cos(theta), np.tan(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0 * phi, cf, -sf], [0.0 * phi, sf / ct, cf / ct]])


def _coupling(cparams):
    """a_v (16b), a_w (16c), a_p (16d) of the controller's model."""
    P = cparams
    a_v = (P.r3_Yr - P.m) / (P.m - P.r3_Yvdot)
    a_w = (P.r3_Zq + P.m) / (P.m - P.r3_Zwdot)
    a_p = P.r4_Kp / (P.Ix - P.r5_Kpdot)
    return a_v, a_w, a_p


def virtual_controls(x, ref, cparams, gains, variant=0) -> dict:
    """Virtual controls and error variables, eqs. (18)-(23), (32)-(35) and Step 3.

    Parameters
    ----------
    x, ref : (12,) array (float or complex)
        Plant and reference state ``[u, v, w, p, q, r, x, y, z, phi, theta, psi]``.
    cparams : PaperParams
        The controller's own model parameters.
    gains : (N_GAINS,) array
        ``pack_gains()`` layout.
    variant : int
        Accepted for symmetry; the virtual controls do not depend on the variant.

    Returns
    -------
    dict with ``alpha_u, alpha_v, alpha_w, alpha_p, alpha_q, alpha_r`` [m/s, rad/s],
    ``alpha_q1, alpha_r1, alpha_q2, alpha_r2`` and errors ``eta1e (3,), eta2e (3,), nu_e (6,),
    z_u, z_v, z_w, z_p, z_q, z_r``.
    """
    x = np.asarray(x)
    ref = np.asarray(ref)
    g = gains
    e = x - ref
    eta1e = e[6:9]
    eta2 = x[9:12]
    eta2e = _wrap(e[9:12], g[G_WRAP_ANGLES] > 0.5)
    nu_e = e[0:6]
    J1 = _J1(eta2)
    J2 = _J2(eta2)
    # (18): alpha_v2 = -J2^-1 (K2 + K3) eta2e
    alpha_v2 = -np.linalg.solve(J2, (g[G_K2] + g[G_K3]) * eta2e)
    alpha_p, alpha_q1, alpha_r1 = alpha_v2
    # (21): alpha_1 = -J1^T (K + K1) eta1e
    alpha_u_eta1, alpha_v, alpha_w = -J1.T @ ((g[G_K] + g[G_K1]) * eta1e)
    z_p = nu_e[3] - alpha_p                                   # (19a)
    alpha_u = np.tanh(nu_e[3]) * g[G_CP] * z_p + alpha_u_eta1   # (20), (22)
    z_u, z_v, z_w = nu_e[0] - alpha_u, nu_e[1] - alpha_v, nu_e[2] - alpha_w   # (23)
    a_v, a_w, _ = _coupling(cparams)
    u = x[0]
    alpha_q2 = -g[G_CQ] * a_w * u * z_w                        # (32)
    alpha_r2 = -g[G_CR] * a_v * u * z_v                        # (33)
    alpha_q = alpha_q1 + alpha_q2                              # (35)
    alpha_r = alpha_r1 + alpha_r2                              # (34)
    return dict(alpha_u=alpha_u, alpha_v=alpha_v, alpha_w=alpha_w, alpha_p=alpha_p, alpha_q=alpha_q,
                alpha_r=alpha_r, alpha_q1=alpha_q1, alpha_r1=alpha_r1, alpha_q2=alpha_q2, alpha_r2=alpha_r2,
                eta1e=eta1e, eta2e=eta2e, nu_e=nu_e, z_u=z_u, z_v=z_v, z_w=z_w, z_p=z_p,
                z_q=nu_e[4] - alpha_q, z_r=nu_e[5] - alpha_r)


def controller_model_rates(x, cparams) -> np.ndarray:
    """x_dot of the controller's model (6b)-(6d), (2), (4), with u_dot, q_dot, r_dot set to 0.

    Parameters
    ----------
    x : (12,) array
    cparams : PaperParams

    Returns
    -------
    (12,) ndarray.  Entries 0, 4, 5 (u_dot, q_dot, r_dot) are 0: the alphas do not depend on q, r
    through their rates, and u_dot = tau_u is supplied separately.
    """
    P = cparams
    u, v, w, p, q, r = x[:6]
    eta2 = x[9:12]
    m = P.m
    vdot = ((P.r3_Yr - m) * u * r + (P.r3_Ywp + m) * w * p + P.r2_Yv * u * v) / (m - P.r3_Yvdot)   # (6b)
    wdot = ((P.r3_Zq + m) * u * q + (P.r3_Zvp - m) * v * p + P.r2_Zw * u * w) / (m - P.r3_Zwdot)   # (6c)
    pdot = ((P.r5_Kqr + P.Iy - P.Iz) * q * r + P.r4_Kp * u * p
            + P.zB_B * math.cos(eta2[1]) * math.sin(eta2[0])) / (P.Ix - P.r5_Kpdot)            # (6d)
    out = np.zeros(12)
    out[1:4] = vdot, wdot, pdot
    out[6:9] = _J1(eta2) @ x[0:3]           # (2)
    out[9:12] = _J2(eta2) @ x[3:6]          # (4)
    return out


def alpha_dots(x, ref, ref_dot, cparams, gains, variant=0, *, u_dot=0.0, step=_H) -> dict:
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


def lyapunov_v3(vc: dict) -> float:
    """V3 of eq. (45) from the dict of ``virtual_controls()``."""
    return float(0.5 * (np.sum(np.real(vc["eta1e"]) ** 2) + np.sum(np.real(vc["eta2e"]) ** 2)
                        + sum(float(np.real(vc[k])) ** 2 for k in ("z_p", "z_u", "z_v", "z_w", "z_q", "z_r"))))


def backstepping_law(x, ref, ref_dot, cparams, gains, variant=0):
    """The control law (13)-(15) with (28), (47), (48): numpy twin of the numba kernel.

    Parameters
    ----------
    x, ref, ref_dot : (12,) array
        Plant state, reference state and its time derivative.
    cparams : PaperParams
        ``paper_params`` of the controller's own vehicle.
    gains : (N_GAINS,) array
        ``pack_gains`` layout.
    variant : int
        0 printed, 1 corrected.

    Returns
    -------
    tau : (4,) ndarray
        Unsaturated ``[T, delta_r, delta_s, delta_b]`` [N, rad, rad, rad], delta_b = -delta_s;
        all NaN when |u| < min_surge or theta within the pitch margin of 90 deg.
    V3 : float
        Eq. (45); NaN in the same cases.
    """
    x = np.asarray(x, dtype=float)
    ref = np.asarray(ref, dtype=float)
    ref_dot = np.asarray(ref_dot, dtype=float)
    P = cparams
    g = gains
    u, v, w, p, q, r = x[:6]
    phi, theta, _ = x[9:12]
    if not (abs(u) >= g[13]) or not (abs(math.cos(theta)) >= g[14]):
        return np.full(4, np.nan), float("nan")
    vc = virtual_controls(x, ref, P, g, variant)
    a_v, a_w, a_p = _coupling(P)
    J1 = _J1(x[9:12])
    J2 = _J2(x[9:12])
    eta1e, eta2e = vc["eta1e"], vc["eta2e"]
    pe = vc["nu_e"][3]
    z_u, z_v, z_w, z_p, z_q, z_r = (vc[k] for k in ("z_u", "z_v", "z_w", "z_p", "z_q", "z_r"))
    # (28): the position cross term is (J1^T eta1e)_1 = x_e c psi c theta + y_e c theta s psi - z_e s theta
    b1 = J1.T @ eta1e
    ad = alpha_dots(x, ref, ref_dot, P, g, variant, u_dot=0.0)
    tau_u = (ref_dot[0] - g[G_CZU1] * z_u - g[G_CZU3] * z_u ** 3 + ad["alpha_u"] - b1[0]
             - z_p * a_p * pe)
    ad = alpha_dots(x, ref, ref_dot, P, g, variant, u_dot=tau_u)
    # (47), (48): the attitude cross terms are (J2^T eta2e)_2 and (J2^T eta2e)_3
    b2 = J2.T @ eta2e
    tau_q = (ref_dot[4] + ad["alpha_q"] - a_w * u * z_w - b2[1] - g[G_CZQ1] * z_q - g[G_CZQ3] * z_q ** 3)
    s48 = 1.0 if variant == 1 else -1.0        # (48) printed: - a_v u z_v; corrected: + a_v u z_v
    tau_r = (ref_dot[5] + ad["alpha_r"] + s48 * a_v * u * z_v - b2[2] - g[G_CZR1] * z_r - g[G_CZR3] * z_r ** 3)
    m = P.m
    T = -((P.r3_Xwq - m) * w * q + (P.r3_Xvr + m) * v * r + P.r2_Xuu * u ** 2 + P.r2_Xvv * v ** 2) \
        + (m - P.r3_Xudot) * tau_u                                                                 # (13)
    delta_s = (((P.Ix - P.r5_Mpr - P.Iz) * p * r - P.r4_Muq * u * q - P.r3_Muw * u * w
                - P.zB_B * math.sin(theta) + (P.Iy - P.r5_Mqdot) * tau_q)
               / (u ** 2 * (P.r3_Mds - 2.0 * P.r3_Mdb)))                                        # (14)
    delta_r = (((P.Iy - P.r5_Npq - P.Ix) * p * q - P.r3_Nv * u * v - P.r4_Nr * u * r
                + (P.Iz - P.r5_Nrdot) * tau_r) / (u ** 2 * P.r3_Ndr))                           # (15)
    return np.array([T, delta_r, delta_s, -delta_s]), lyapunov_v3(vc)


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

    vehicle: Vehicle = field(default_factory=lambda: load_vehicle("nps-auv-ii-paper"))
    environment: Environment = field(default_factory=lambda: load_environment("paper"))
    gains: BacksteppingGains = field(default_factory=load_gains)
    variant: str = "printed"
    cparams: PaperParams = field(init=False, repr=False)
    gains_packed: np.ndarray = field(init=False, repr=False)
    variant_id: int = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "variant_id", variant_code(self.variant))
        object.__setattr__(self, "cparams", paper_params(self.vehicle, self.environment))
        object.__setattr__(self, "gains_packed", pack_gains(self.gains))
        assert isinstance(self.cparams, PaperParams) and self.gains_packed.shape == (N_GAINS,)

    @property
    def fin_limit_rad(self) -> float:
        return self.gains.fin_limit_rad

    def control(self, t, x, ref, ref_dot, *, backend: str = "numba"):
        """Unsaturated command and V3 at one instant.

        Parameters
        ----------
        t : float [s] (unused: the law is static in (x, ref, ref_dot))
        x, ref, ref_dot : (12,) array
        backend : {"numba", "numpy"}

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
            from ..simulation._kernels.backstepping import backstepping_control
            tau = np.empty(4)
            V3 = backstepping_control(x, ref, ref_dot, self.cparams, self.gains_packed, self.variant_id, tau)
        elif backend == "numpy":
            tau, V3 = backstepping_law(x, ref, ref_dot, self.cparams, self.gains_packed, self.variant_id)
        else:
            raise ConfigError(f"unknown backend {backend!r}; choose 'numba' or 'numpy'")
        if not math.isfinite(V3):
            if not abs(x[0]) >= self.gains.min_surge_m_s:
                raise ControlError(
                    f"surge speed u = {x[0]:.4g} m/s is below min_surge_m_s = {self.gains.min_surge_m_s} m/s: "
                    "the law divides by u^2 in (14), (15); keep the vehicle moving or lower min_surge_m_s")
            raise ControlError(
                f"pitch theta = {math.degrees(x[10]):.3f} deg is within {self.gains.pitch_margin_deg} deg of "
                "+/-90 deg, where J2^-1 in (18) is singular")
        return tau, float(V3)

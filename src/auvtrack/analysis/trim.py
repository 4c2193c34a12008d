"""Screw-motion (trim) references of model (6): straight lines and steady helices.

A trim ("trimming trajectory") has constant body velocities nu and constant roll and pitch; the
vehicle turns at a constant rate omega about the NED z axis and climbs/dives at a constant
rate.  Model (6) is invariant under NED yaw rotation and translation, so along a trim the
closed loop written in the reference's co-moving frame is time invariant (see
``auvtrack.analysis.linearize``).  These references are used by the analysis and as a
stand-in reference in tests; the planner (``auvtrack.planning``) is the production source.

Two helices of Sec. IV are offered:

* ``steady_helix()`` -- dynamically consistent: (6b), (6c), (6d) hold at steady state, so
  ``state_dot`` equals model (6) with the trim inputs (the ``consistent`` reference);
* ``printed_helix()`` -- the printed values (56d)-(56l) with psi_R = pi/2 + psi0 + 0.02 t,
  where psi0 is computed (docs/errata.md section 3: the printed 0.02 t drops a constant).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import PlanningError
from ..models.kinematics import J1, J1_rows, J2_inverse
from ..models.paper import paper_body_rates, paper_rhs, rudder_from_moment, stern_from_moment

__all__ = ["ScrewReference", "straight_line", "steady_helix", "printed_helix", "trim_inputs"]


@dataclass(frozen=True)
class ScrewReference:
    """A reference whose state is a screw motion of ``state0``.

    Attributes
    ----------
    state0 : (12,) array
        Reference state at t = 0.
    omega : float [rad/s]
        Turn rate about NED z (psi_R_dot).
    center : (2,) array [m]
        NED (x, y) of the turn axis (ignored when omega = 0).
    velocity : (3,) array [m/s]
        For omega = 0 the NED velocity; for omega != 0 only the z component (climb rate) is used.
    feedforward0 : (4,) array
        Trim inputs ``[T, delta_r, delta_s, delta_b]`` (for information).
    dt, duration : float [s]
        Grid of ``t``, ``state``, ``state_dot`` (for the simulator).
    name : str
    """

    state0: np.ndarray
    omega: float
    center: np.ndarray
    velocity: np.ndarray
    feedforward0: np.ndarray
    dt: float = 0.01
    duration: float = 300.0
    name: str = "trim"
    mode: str = "trim"

    @property
    def t(self) -> np.ndarray:
        return np.arange(int(round(self.duration / self.dt)) + 1) * self.dt

    def _eval(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s0 = self.state0
        S = np.repeat(s0[None, :], len(t), axis=0)
        D = np.zeros_like(S)
        if self.omega == 0.0:
            S[:, 6:9] = s0[6:9] + t[:, None] * self.velocity
            D[:, 6:9] = self.velocity
        else:
            c = self.center
            a = self.omega * t
            dx, dy = s0[6] - c[0], s0[7] - c[1]
            S[:, 6] = c[0] + np.cos(a) * dx - np.sin(a) * dy
            S[:, 7] = c[1] + np.sin(a) * dx + np.cos(a) * dy
            S[:, 8] = s0[8] + self.velocity[2] * t
            S[:, 11] = s0[11] + a
            D[:, 6] = -self.omega * (S[:, 7] - c[1])
            D[:, 7] = self.omega * (S[:, 6] - c[0])
            D[:, 8] = self.velocity[2]
            D[:, 11] = self.omega
        return S, D

    @property
    def state(self) -> np.ndarray:
        return self._eval(self.t)[0]

    @property
    def state_dot(self) -> np.ndarray:
        return self._eval(self.t)[1]

    @property
    def feedforward(self) -> np.ndarray:
        return np.repeat(self.feedforward0[None, :], len(self.t), axis=0)

    def at(self, t: float):
        """(state (12,), state_dot (12,), feedforward (4,)) at time t [s]."""
        S, D = self._eval(t)
        return S[0], D[0], self.feedforward0.copy()

    def with_grid(self, *, dt: float, duration: float) -> ScrewReference:
        return ScrewReference(
            self.state0, self.omega, self.center, self.velocity, self.feedforward0, dt, duration, self.name, self.mode
        )

    def generator(self, x) -> np.ndarray:
        """Velocity field xi(x) of the screw group at state x (positions and psi only), (12,)."""
        xi = np.zeros(12)
        if self.omega == 0.0:
            xi[6:9] = self.velocity
        else:
            xi[6] = -self.omega * (x[7] - self.center[1])
            xi[7] = self.omega * (x[6] - self.center[0])
            xi[8] = self.velocity[2]
            xi[11] = self.omega
        return xi


def trim_inputs(x, params) -> np.ndarray:
    """Inputs that make u_dot = q_dot = r_dot = 0 in (6a), (6e), (6f) at state x (delta_b = -delta_s).

    Model (6) at zero input gives the accelerations to cancel; T, and the fin moments through
    ``auvtrack.models.paper.stern_from_moment()`` and ``auvtrack.models.paper.rudder_from_moment()``.
    """
    P = params
    u, v, w, p, q, r = (float(a) for a in x[:6])
    phi, theta, psi = (float(a) for a in x[9:12])
    udot, _, _, _, qdot, rdot, ur = paper_body_rates(
        P,
        u,
        v,
        w,
        p,
        q,
        r,
        J1_rows(phi, theta, psi),
        math.cos(theta),
        math.sin(phi),
        math.sin(theta),
        0.0,
        0.0,
        0.0,
        0.0,
    )
    T = -(P.m - P.r3_Xudot) * udot
    ds = stern_from_moment(P, ur, -(P.Iy - P.r5_Mqdot) * qdot)
    dr = rudder_from_moment(P, ur, -(P.Iz - P.r5_Nrdot) * rdot)
    return np.array([T, dr, ds, -ds])


def straight_line(params, *, speed_m_s: float = 1.431, dt: float = 0.01, duration: float = 300.0) -> ScrewReference:
    """Straight horizontal line along NED x at constant surge: an exact trim of (6)."""
    s0 = np.zeros(12)
    s0[0] = speed_m_s
    return ScrewReference(
        s0,
        0.0,
        np.zeros(2),
        np.array([speed_m_s, 0.0, 0.0]),
        trim_inputs(s0, params),
        dt,
        duration,
        "straight-line",
        "consistent",
    )


def steady_helix(
    params,
    *,
    radius_m: float = 70.0,
    omega_rad_s: float = 0.02,
    climb_m_s: float = 0.3,
    dt: float = 0.01,
    duration: float = 300.0,
) -> ScrewReference:
    """The helix (56a-c), x = R cos(omega t), y = R sin(omega t), z = c t, as a consistent trim of (6).

    Solves for (u, v, w, phi, theta, psi0) such that J1(eta2) nu1 equals the helix tangent (2) and
    (6b), (6c), (6d) are at rest with nu2 = J2^-1(eta2) [0, 0, omega] (4); psi_R = pi/2 + psi0 + omega t.
    """
    from scipy.optimize import fsolve

    target = np.array([0.0, radius_m * omega_rad_s, climb_m_s])

    def state_of(z):
        u, v, w, phi, theta, psi0 = z
        s = np.zeros(12)
        s[0:3] = u, v, w
        s[3:6] = J2_inverse((phi, theta, 0.0)) @ np.array([0.0, 0.0, omega_rad_s])
        s[6] = radius_m
        s[9:12] = phi, theta, math.pi / 2 + psi0
        return s

    def residual(z):
        s = state_of(z)
        xd = paper_rhs(0.0, s, trim_inputs(s, params), params)
        return np.r_[J1(s[9:12]) @ s[0:3] - target, xd[1:4]]

    speed = float(np.linalg.norm(target))
    z0 = np.array([speed, 0.0, 0.0, 0.0, -math.atan2(climb_m_s, radius_m * omega_rad_s), 0.0])
    z, info, ier, msg = fsolve(residual, z0, full_output=True, xtol=1e-14)
    if ier != 1 or np.max(np.abs(residual(z))) > 1e-9:
        raise PlanningError(f"steady helix trim not found ({msg}); residual {np.max(np.abs(residual(z))):.3g}")
    s0 = state_of(z)
    return ScrewReference(
        s0,
        omega_rad_s,
        np.zeros(2),
        np.array([0.0, 0.0, climb_m_s]),
        trim_inputs(s0, params),
        dt,
        duration,
        "steady-helix",
        "consistent",
    )


def printed_helix(params, *, dt: float = 0.01, duration: float = 300.0) -> ScrewReference:
    """The printed Sec. IV reference (56a)-(56l); psi_R = pi/2 + psi0 + 0.02 t with psi0 chosen so
    that J1(eta2_R) nu1_R points along the helix tangent in the horizontal plane (docs/errata.md section 3)."""
    u, v, w = 1.431, -0.0448, 0.436e-3
    p, q, r = 4.19e-3, -0.131e-3, 0.0196
    phi, theta = -6.71e-3, -0.211
    # heading offset: horizontal NED velocity direction must be +y at t = 0
    s = np.zeros(12)
    s[:6] = u, v, w, p, q, r
    s[9:12] = phi, theta, 0.0
    vel = J1(s[9:12]) @ s[:3]
    psi0 = -math.atan2(vel[1], vel[0])
    s[11] = math.pi / 2 + psi0
    s[6] = 70.0
    return ScrewReference(
        s, 0.02, np.zeros(2), np.array([0.0, 0.0, 0.3]), trim_inputs(s, params), dt, duration, "printed-helix", "paper"
    )

"""Linearisation of the closed loop (model (6) + backstepping law) about a trim reference.

Along a screw-motion reference (straight line, steady helix; ``auvtrack.analysis.trim``)
the closed loop is equivariant under NED yaw rotation and translation: model (6) is, and the
law uses only body-frame position errors J1^T eta1e (21), Euler-angle errors and body rates.
Writing x = g_t z with g_t the reference's screw motion gives the *autonomous* system

    z_dot = G(z) = f(z, tau(z, ref(0), ref_dot(0))) - xi(z),      (co-moving frame)

with xi the screw generator.  Its equilibria are the closed loop's steady (periodic in NED)
motions; the eigenvalues of dG/dz there are the Floquet exponents of the periodic orbit in NED,
exactly (not a frozen-time approximation).  ``monodromy()`` computes the Floquet multipliers
independently, from the NED flow over one period, as a cross-check.

Jacobians are central finite differences (the law itself contains complex-step derivatives, so
a second complex step is not available); step 1e-6 relative, accuracy ~1e-8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.kernels import backstepping_kernel as backstepping_control
from ..models.paper import paper_rhs

__all__ = [
    "closed_loop_rhs",
    "comoving_rhs",
    "find_steady_motion",
    "jacobian",
    "LinearisationResult",
    "linearise",
    "transition_exponents",
    "perturbation_growth_rate",
]


def closed_loop_rhs(x, ref, ref_dot, plant_params, cparams, gains, variant, fin_limit_rad=None):
    """x_dot of model (6) under the law (13)-(15); optional fin saturation (inactive for linearisation)."""
    tau = np.empty(4)
    backstepping_control(np.ascontiguousarray(x, dtype=np.float64), ref, ref_dot, cparams, gains, variant, tau)
    if fin_limit_rad is not None:
        tau[1:] = np.clip(tau[1:], -fin_limit_rad, fin_limit_rad)
    return paper_rhs(0.0, x, tau, plant_params)


def comoving_rhs(z, reference, plant_params, cparams, gains, variant):
    """G(z) of the co-moving (autonomous) closed loop along a screw reference, (12,)."""
    ref, ref_dot, _ = reference.at(0.0)
    return closed_loop_rhs(z, ref, ref_dot, plant_params, cparams, gains, variant) - reference.generator(z)


def jacobian(f, z, rel_step=1e-6):
    """Central-difference Jacobian of f: R^n -> R^n at z, (n, n)."""
    z = np.asarray(z, dtype=float)
    n = z.size
    J = np.empty((n, n))
    for i in range(n):
        h = rel_step * max(1.0, abs(z[i]))
        zp = z.copy()
        zp[i] += h
        zm = z.copy()
        zm[i] -= h
        J[:, i] = (f(zp) - f(zm)) / (2 * h)
    return J


def find_steady_motion(reference, plant_params, cparams, gains, variant):
    """Equilibrium z* of the co-moving closed loop (the steady tracking offset), starting at ref(0).

    Returns (z*, max |G(z*)|).  With the controller's model equal to the plant and a consistent
    reference, z* = ref(0) exactly.
    """
    from scipy.optimize import root

    z0, _, _ = reference.at(0.0)
    f = lambda z: comoving_rhs(z, reference, plant_params, cparams, gains, variant)
    sol = root(f, z0, jac=lambda z: jacobian(f, z), method="hybr", tol=1e-13)
    return sol.x, float(np.max(np.abs(f(sol.x))))


@dataclass(frozen=True)
class LinearisationResult:
    """Closed-loop linearisation about a steady motion.

    Attributes
    ----------
    steady_state : (12,) array
        z*, the steady closed-loop state at t = 0 (equals ref(0) without parameter errors).
    residual : float
        max |G(z*)|.
    A : (12, 12) array
        dG/dz at z* (co-moving frame; Floquet exponents for a helix, eigenvalues for a line).
    eigenvalues : (12,) complex array, sorted by decreasing real part.
    offset : (12,) array
        z* - ref(0): the steady tracking error.
    """

    steady_state: np.ndarray
    residual: float
    A: np.ndarray
    eigenvalues: np.ndarray
    offset: np.ndarray

    @property
    def max_real(self) -> float:
        return float(np.max(self.eigenvalues.real))

    @property
    def stable(self) -> bool:
        return self.max_real < 0.0


def linearise(reference, plant_params, cparams, gains, variant, *, at_reference: bool = False):
    """Linearise the co-moving closed loop about its steady motion (or about ref(0)).

    Parameters
    ----------
    reference : ScrewReference
    plant_params, cparams : (35,) array
        Plant's and controller's ``paper_params()``.
    gains : (16,) array
    variant : int
    at_reference : bool
        Linearise at ref(0) instead of the steady motion (identical without parameter errors).

    Returns
    -------
    LinearisationResult
    """
    ref0, _, _ = reference.at(0.0)
    if at_reference:
        z, res = (
            ref0.copy(),
            float(np.max(np.abs(comoving_rhs(ref0, reference, plant_params, cparams, gains, variant)))),
        )
    else:
        z, res = find_steady_motion(reference, plant_params, cparams, gains, variant)
    f = lambda s: comoving_rhs(s, reference, plant_params, cparams, gains, variant)
    A = jacobian(f, z)
    ev = np.linalg.eigvals(A)
    ev = ev[np.argsort(-ev.real)]
    return LinearisationResult(z, res, A, ev, z - ref0)


def transition_exponents(reference, controller, *, horizon=20.0, dt=0.01, eps=1e-9, vehicle=None, environment=None):
    """Floquet-type exponents from the simulated NED flow over ``horizon``, independent of ``linearise()``.

    Phi(tau) (central differences of the sampled closed loop, ``auvtrack.simulation.simulate()``,
    fins unlimited) is mapped back to the co-moving frame, M = Dg_tau^-1 Phi(tau), where Dg_tau
    rotates positions by omega tau about NED z.  If the co-moving reduction is right, the
    eigenvalues of M are exp(lambda tau) with lambda the eigenvalues of ``linearise()``; over a
    full period 2 pi / omega (Dg = I) M is the monodromy matrix and these are the Floquet multipliers.
    Requires the reference to be the closed loop's own orbit (controller model = plant, consistent
    reference).  ``horizon`` is kept short so that strongly growing or decaying directions stay resolvable.

    Returns
    -------
    exponents : (12,) complex, log(eig M) / tau, sorted by decreasing real part [1/s]
    """
    from ..simulation import Actuators, Guards, simulate

    ref = reference.with_grid(dt=dt, duration=horizon)
    ref0, _, _ = reference.at(0.0)

    def flow(x0):
        res = simulate(
            x0,
            duration=horizon,
            dt=dt,
            controller=controller,
            reference=ref,
            vehicle=vehicle,
            environment=environment,
            actuators=Actuators(fin_limit_rad=math.pi / 2),
            guards=Guards(divergence_m=1e9),
        )
        return res.x[-1]

    Phi = np.empty((12, 12))
    for i in range(12):
        e = np.zeros(12)
        e[i] = eps
        Phi[:, i] = (flow(ref0 + e) - flow(ref0 - e)) / (2 * eps)
    a = reference.omega * horizon
    Dg = np.eye(12)
    Dg[6:8, 6:8] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    M = np.linalg.solve(Dg, Phi)
    lam = np.log(np.linalg.eigvals(M).astype(complex)) / horizon
    return lam[np.argsort(-lam.real)]


def perturbation_growth_rate(
    reference, controller, *, vehicle=None, environment=None, duration=40.0, dt=0.01, eps=1e-8, direction=None
):
    """Measured exponential growth rate [1/s] of a small perturbation of the reference orbit.

    Simulates from ref(0) + eps d (d: ``direction``, default the body-lateral position y) and fits
    log |x(t) - ref(t)| over the second half of ``duration``.  Compare with the largest real part
    of ``linearise()`` (a cross-check usable also when a full-period monodromy would overflow).
    """
    from ..simulation import Actuators, Guards, simulate

    ref = reference.with_grid(dt=dt, duration=duration)
    ref0, _, _ = reference.at(0.0)
    d = np.zeros(12) if direction is None else np.asarray(direction, dtype=float)
    if direction is None:
        d[7] = 1.0
    res = simulate(
        ref0 + eps * d,
        duration=duration,
        dt=dt,
        controller=controller,
        reference=ref,
        vehicle=vehicle,
        environment=environment,
        actuators=Actuators(fin_limit_rad=math.pi / 2),
        guards=Guards(divergence_m=1e9),
    )
    err = np.linalg.norm(res.x - res.reference, axis=1)
    k = len(err) // 2
    slope = np.polyfit(res.t[k:], np.log(err[k:]), 1)[0]
    return float(slope)

"""Local stability evidence for ``constrained`` on the full plant: eigenvalues of the linearised
sampled-data closed loop with every limit inactive.

Along the Sec. IV helix (a screw motion) the full plant without current is equivariant under NED
yaw rotation and translation, and so is the law (body-frame position errors, Euler-angle errors,
body rates; its integrator and filters live in body axes).  In co-moving coordinates

    z = (nu, Rz(psi_R)^T (eta1 - eta1_R), phi, theta, psi - psi_R, actuator states, controller state)

(the NED crab-angle integrator (s_n, s_e) is rotated by Rz(psi_R)^T like the position error)

one sample of the loop (law, zero-order hold, RK4 step of ``npsauv``) is a map z_{k+1} = F(z_k) that does
not depend on k.  Its Jacobian at the steady motion has eigenvalues mu; log(mu) / dt are the Floquet
exponents of the periodic closed loop (the discrete counterpart of ``analysis.linearize``).  The Jacobian
is a central difference (``analysis.linearize.jacobian``, step 1e-7 relative); the steady motion is the state a long run converges to.
"""

from __future__ import annotations

import math

import numpy as np

from ..control.constrained_kernel import ConstrainedState, constrained_control
from ..simulation.full_constrained import rk4_step_full_first_status
from .linearize import jacobian

__all__ = ["comoving", "absolute", "sample_map", "floquet_exponents", "steady_helix_exponents"]

_CS_FIELDS = tuple(f for f in ConstrainedState._fields if f != "started")


def comoving(x17: np.ndarray, s: ConstrainedState, ref: np.ndarray) -> np.ndarray:
    """z of the module docstring (17 plant + 14 controller entries)."""
    c, sn = math.cos(ref[11]), math.sin(ref[11])
    e = x17[6:9] - ref[6:9]
    ep = [c * e[0] + sn * e[1], -sn * e[0] + c * e[1], e[2]]
    dpsi = (x17[11] - ref[11] + math.pi) % (2.0 * math.pi) - math.pi
    cs = [getattr(s, f) for f in _CS_FIELDS]
    i, j = _CS_FIELDS.index("s_n"), _CS_FIELDS.index("s_e")  # NED vector: rotate like eta1e
    cs[i], cs[j] = c * s.s_n + sn * s.s_e, -sn * s.s_n + c * s.s_e
    return np.r_[x17[:6], ep, x17[9], x17[10], dpsi, x17[12:17], cs]


def absolute(z: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, ConstrainedState]:
    """Inverse of :func:`comoving` at the reference sample ``ref``."""
    c, sn = math.cos(ref[11]), math.sin(ref[11])
    x = np.empty(17)
    x[:6] = z[:6]
    x[6] = ref[6] + c * z[6] - sn * z[7]
    x[7] = ref[7] + sn * z[6] + c * z[7]
    x[8] = ref[8] + z[8]
    x[9], x[10], x[11] = z[9], z[10], ref[11] + z[11]
    x[12:17] = z[12:17]
    vals = dict(zip(_CS_FIELDS, (float(a) for a in z[17:])), started=1.0)
    a, b = vals["s_n"], vals["s_e"]
    vals["s_n"], vals["s_e"] = c * a - sn * b, sn * a + c * b
    return x, ConstrainedState(**vals)


def sample_map(z, k: int, ref, ref_dot, P, controller, dt: float) -> np.ndarray:
    """F(z): one sample of the closed loop from reference sample k to k + 1, in co-moving coordinates."""
    x, s = absolute(np.asarray(z, dtype=float), ref[k])
    ok, cmd, _, s2 = constrained_control(
        x[:12], ref[k], ref_dot[k], s, controller.model, controller.propeller, controller.gains, dt
    )
    if not ok:
        raise ArithmeticError("the law is not defined at this state (surge or pitch guard)")
    ui = np.array(cmd, dtype=float)
    k1, k2, k3, k4, xt, out = (np.empty(17) for _ in range(6))
    status, _ = rk4_step_full_first_status(x, ui, P, dt, k1, k2, k3, k4, xt, out)
    if status != 0:
        raise ArithmeticError(f"plant step failed (model status {status})")
    return comoving(out, s2, ref[k + 1])


def floquet_exponents(
    z_star, k: int, ref, ref_dot, P, controller, dt: float, rel_step: float = 1e-7
) -> tuple[np.ndarray, float]:
    """(exponents log(mu)/dt sorted by real part, descending; fixed-point residual |F(z*) - z*|_inf)."""
    z_star = np.asarray(z_star, dtype=float)
    n = z_star.size
    J = jacobian(lambda z: sample_map(z, k, ref, ref_dot, P, controller, dt), z_star, rel_step=rel_step)
    residual = float(np.max(np.abs(sample_map(z_star, k, ref, ref_dot, P, controller, dt) - z_star)))
    mu = np.linalg.eigvals(J).astype(complex)
    lam = np.full(n, -np.inf + 0j)  # mu = 0: states replaced every sample (last commands)
    nz = np.abs(mu) > 1e-300
    lam[nz] = np.log(mu[nz]) / dt
    return lam[np.argsort(-lam.real)], residual


def steady_helix_exponents(
    *, duration: float = 600.0, dt: float = 0.01, settle_samples: int = 200, stage: str | None = None
):
    """Exponents of ``constrained`` at its steady motion on the Sec. IV helix (full plant, +10 %
    controller errors, no current): the state a ``duration`` run converges to, refined by
    ``settle_samples`` iterations of F.  Returns (exponents, residual, final position error of the run)."""
    from ..simulation.simulate import sample_reference
    from .constrained import run_constrained_section_iv, section_iv_controller
    from .reproduction import section_iv_reference

    ref = section_iv_reference("paper", duration=duration + 1.0, dt=dt)
    run = run_constrained_section_iv(duration=duration, dt=dt, reference=ref, stage=stage)
    res = run["result"]
    k = len(res.t) - 1
    R, Rd = sample_reference(ref, np.arange(k + 2) * dt)
    ctrl, P = section_iv_controller(stage=stage)
    z = comoving(np.asarray(res.x[-1]), ConstrainedState(**res.stats["controller_state"]), R[k])
    for _ in range(settle_samples):
        z = sample_map(z, k, R, Rd, P, ctrl, dt)
    lam, residual = floquet_exponents(z, k, R, Rd, P, ctrl, dt)
    return lam, residual, run["final_position_error_m"]

"""Sign choices of the cross terms of (32), (33), (47), (48) on a straight level line (exact parameters).

    python tests/reference/sign_study.py

For each of the 16 sign choices (relative to the printed law) it linearises the closed loop
(model (6) + the law of ``_independent_printed_law``) at zero error, A = df/dx, and evaluates the
Hessian of V3' at zero error.  V3 (45) is 0.5 |zeta(e)|^2 with zeta = (eta1e, eta2e, z_p, z_u, z_v,
z_w, z_q, z_r) and zeta(0) = 0, so with T = d zeta / d e at 0 and e' = A e + O(|e|^2):

    V3' = e^T T^T T A e + O(|e|^3),   Hessian H = T^T T A + A^T T^T T.

H indefinite (eigenvalues of both signs) means V3' > 0 at points arbitrarily close to zero error:
V3 is then not a Lyapunov function of that closed loop, whatever the gains' sizes in the proof.
Central differences, step 1e-6 (accuracy ~1e-8).
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import _independent_printed_law as L

SIGN_KEYS = ("alpha_q2_sign", "alpha_r2_sign", "zw_cross_sign", "zv_cross_sign")
LATERAL = [1, 3, 5, 7, 9, 11]  # v, p, r, y, phi, psi


def straight_level(u0: float = 1.43):
    ref = np.zeros(12)
    ref[0], ref[8] = u0, 10.0
    rd = np.zeros(12)
    rd[6] = u0
    return ref, rd


def _params():
    from auvtrack.models.paper import paper_params
    from auvtrack.vehicles import load_environment, load_vehicle

    return paper_params(load_vehicle("nps-auv-ii-paper"), load_environment("paper"))


def _zeta(x, ref, rd, P, mods):
    _, _, parts = L.printed_law(x, ref, rd, P, L.PAPER_GAINS, mods=mods, return_parts=True)
    e = x - ref
    return np.array([*e[6:12], parts["z_p"], parts["z_u"], parts["z_v"], parts["z_w"], parts["z_q"], parts["z_r"]])


def _jac(f, x0, h=1e-6):
    cols = []
    for j in range(12):
        d = np.zeros(12)
        d[j] = h
        cols.append((f(x0 + d) - f(x0 - d)) / (2 * h))
    return np.array(cols).T


def study(signs, u0: float = 1.43) -> dict:
    P = _params()
    ref, rd = straight_level(u0)
    mods = dict(zip(SIGN_KEYS, map(float, signs)))
    A = _jac(lambda x: L.closed_loop_rhs(x, ref, rd, P, P, L.PAPER_GAINS, mods=mods), ref)
    T = _jac(lambda x: _zeta(x, ref, rd, P, mods), ref)
    M = T.T @ T
    H = M @ A + A.T @ M
    hev = np.linalg.eigvalsh(0.5 * (H + H.T))
    ev = np.linalg.eigvals(A)
    lat = np.linalg.eigvals(A[np.ix_(LATERAL, LATERAL)])
    lat = sorted(lat, key=lambda z: (-z.real, -z.imag))
    return dict(
        signs=tuple(signs),
        max_real=float(ev.real.max()),
        lateral=lat[:3],
        hess_min=float(hev.min()),
        hess_max=float(hev.max()),
        T_cond=float(np.linalg.cond(T)),
    )


def sign_choice_table() -> list[dict]:
    return [study(s) for s in itertools.product((1, -1), repeat=4)]


if __name__ == "__main__":
    for r in sign_choice_table():
        print(
            r["signs"],
            f"{r['max_real']:+.4f}",
            [f"{z:.3f}" for z in r["lateral"]],
            f"{r['hess_min']:+.4g} {r['hess_max']:+.4g}",
            f"cond T {r['T_cond']:.3g}",
        )

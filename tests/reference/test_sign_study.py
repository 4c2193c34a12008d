"""V3' at zero error is indefinite for every sign choice of the cross terms (docs/controller.md section 5).

Cross-check of the Hessian formula of ``sign_study``: V3' measured directly (central difference of V3
along the closed-loop flow and the reference's motion) at a small error along the Hessian's top
eigenvector is positive and matches 0.5 e^T H e.
"""

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
import _independent_printed_law as L
import sign_study as S


@pytest.mark.parametrize("signs", list(itertools.product((1, -1), repeat=4)))
def test_v3_dot_hessian_indefinite_for_every_sign_choice(signs):
    r = S.study(signs)
    assert r["hess_min"] < -1.0 and r["hess_max"] > 1.0


def test_hessian_matches_v3_dot_measured_along_the_flow():
    P = S._params()
    ref, rd = S.straight_level()
    mods = dict(zip(S.SIGN_KEYS, (1.0, 1.0, 1.0, -1.0)))  # the corrected law
    A = S._jac(lambda x: L.closed_loop_rhs(x, ref, rd, P, P, L.PAPER_GAINS, mods=mods), ref)
    T = S._jac(lambda x: S._zeta(x, ref, rd, P, mods), ref)
    H = T.T @ T @ A + A.T @ T.T @ T
    w, V = np.linalg.eigh(0.5 * (H + H.T))
    e = 1e-4 * V[:, -1]
    x = ref + e

    def V3(x_, ref_):
        return L.printed_law(x_, ref_, rd, P, L.PAPER_GAINS, mods=mods)[1]

    assert V3(x, ref) == pytest.approx(0.5 * np.sum(S._zeta(x, ref, rd, P, mods) ** 2), rel=1e-12)
    f = L.closed_loop_rhs(x, ref, rd, P, P, L.PAPER_GAINS, mods=mods)
    h = 1e-6
    v3dot = (V3(x + h * f, ref + h * rd) - V3(x - h * f, ref - h * rd)) / (2 * h)
    assert v3dot > 0.0
    assert v3dot == pytest.approx(0.5 * e @ H @ e, rel=1e-3)

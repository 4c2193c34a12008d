"""Model (6) (auvtrack.models.paper) against the full model, and the typo corrections of docs/errata.md section 2.

Sources: the paper's eq. (6) and Sec. II.B; docs/errata.md (typos, constants);
Healey & Lienard (1993) coefficient values as in MSS npsauv.m (commit 736a3d1).

1. Cross-check.  The full model (models.npsauv) reduced to the terms that (6) contains
   (every other coefficient zero, no cross-flow, paper rigid body and rho = 1000, both bow
   planes = delta_b, shaft speed from shaft_speed_from_thrust) must equal (6): exactly so
   (1e-10) with the Newton-Euler signs (variant "corrected"); with npsauv.m's own signs
   (variant "mss") it differs by exactly 2 m (v p - u q) in heave and -2 (Iz - Ix) p r in pitch.
2. Typos.  Each correction of the printed (6) is pinned by a derivative of paper_rhs whose
   value is computed here from the constants of docs/errata.md section 2; the printed version gives another value.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auvtrack.models.npsauv import npsauv_params, npsauv_rhs, shaft_speed_from_thrust
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.vehicles import CrossFlow, load_environment, load_vehicle
from auvtrack.vehicles.coefficients import HYDRODYNAMIC_NAMES, PAPER_MODEL_COEFFICIENTS

PAPER = load_vehicle("nps-auv-ii-paper")
MSS = load_vehicle("nps-auv-ii-mss")
ENV = load_environment("paper")

# Paper Sec. II.B and docs/errata.md section 2 constants, typed here (independent of the data files); the 27
# coefficients of (6) are the ``errata_paper_coefficients`` fixture of tests/conftest.py.
RHO, L, M_KG = 1000.0, 5.3, 5454.54
IX, IY, IZ, B_N, Z_CB = 2038.0, 13587.0, 13587.0, 53400.0, -0.061
R2, R3, R4, R5 = (0.5 * RHO * L**i for i in (2, 3, 4, 5))
PP = paper_params(PAPER, ENV)


def test_paper_data_match_notes_and_mss(errata_paper_coefficients):
    """The data files against the coefficients of docs/errata.md section 2 (tests/conftest.py)."""
    assert set(errata_paper_coefficients) == set(PAPER_MODEL_COEFFICIENTS)
    for name, value in errata_paper_coefficients.items():
        assert PAPER.hydro[name] == value, name
        assert MSS.hydro[name] == value, name  # the same Healey & Lienard values
    rb = PAPER.rigid_body
    assert (rb.mass_kg, rb.Ix_kg_m2, rb.Iy_kg_m2, rb.Iz_kg_m2, rb.length_m) == (M_KG, IX, IY, IZ, L)
    assert rb.z_cb_m == Z_CB and rb.buoyancy_N == B_N and ENV.density_kg_m3 == RHO


# ----------------------------------------------------------------------------- 1. cross-check
def _reduced_full_params(variant):
    """Full-model parameters holding only the terms of (6), with the paper's constants."""
    hydro = {n: 0.0 for n in HYDRODYNAMIC_NAMES}
    hydro.update({n: PAPER.hydro[n] for n in PAPER_MODEL_COEFFICIENTS})
    veh = dataclasses.replace(
        MSS,
        rigid_body=PAPER.rigid_body,
        hydro=hydro,
        crossflow=CrossFlow(Cdy=0.0, Cdz=0.0, height_m=0.53, breadth_m=0.53, n_strips=10),
        propulsion=dataclasses.replace(MSS.propulsion, max_speed_rpm=1e7),
    )  # no shaft saturation
    return npsauv_params(veh, ENV, variant=variant)


def _states(rng, n):
    X = np.empty((n, 12))
    X[:, 0] = rng.uniform(0.5, 2.5, n)
    X[:, 1:3] = rng.uniform(-0.3, 0.3, (n, 2))
    X[:, 3:6] = rng.uniform(-0.2, 0.2, (n, 3))
    X[:, 6:9] = rng.uniform(-50, 50, (n, 3))
    X[:, 9:11] = rng.uniform(-0.5, 0.5, (n, 2))
    X[:, 11] = rng.uniform(-3, 3, n)
    TAU = np.column_stack([rng.uniform(-50, 400, n), rng.uniform(-0.3, 0.3, (n, 3))])
    return X, TAU


def _full_from_paper(x12, tau, P):
    T, dr, ds, db = tau
    n_rpm = shaft_speed_from_thrust(T, x12[0], P)
    x = np.concatenate([x12, [dr, ds, db, db, n_rpm]])
    return npsauv_rhs(0.0, x, x[12:], P)


def test_reduced_full_model_with_newton_euler_signs_is_model_6():
    P = _reduced_full_params("corrected")
    rng = np.random.default_rng(6)
    X, TAU = _states(rng, 200)
    for x, tau in zip(X, TAU):
        full = _full_from_paper(x, tau, P)
        np.testing.assert_allclose(full[:12], paper_rhs(0.0, x, tau, PP), rtol=1e-10, atol=1e-13)
        np.testing.assert_array_equal(full[12:], 0.0)  # actuator states at their commands


def test_reduced_full_model_with_npsauv_signs_differs_by_the_heave_and_pitch_terms():
    """The heave-sign finding: npsauv.m has +m (v p - u q), (6c) and Newton-Euler m (u q - v p)."""
    P = _reduced_full_params("mss")
    rng = np.random.default_rng(7)
    X, TAU = _states(rng, 200)
    for x, tau in zip(X, TAU):
        u, v, p, q, r = x[0], x[1], x[3], x[4], x[5]
        diff = _full_from_paper(x, tau, P)[:12] - paper_rhs(0.0, x, tau, PP)
        expect = np.zeros(12)
        expect[2] = 2.0 * M_KG * (v * p - u * q) / (M_KG - R3 * -0.24)
        expect[4] = -2.0 * (IZ - IX) * p * r / (IY - R5 * -0.017)
        np.testing.assert_allclose(diff, expect, rtol=1e-8, atol=1e-13)


# ----------------------------------------------------------------------------- 2. typos
X0 = np.array([1.431, -0.0448, 0.02, 0.01, 0.02, 0.03, 10.0, 20.0, 5.0, 0.0, 0.0, 0.4])
TAU0 = np.array([150.0, 0.02, 0.03, -0.03])
H = 1e-3
IDX = {n: i for i, n in enumerate(("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"))}
OUT = IDX
TIN = {"T": 0, "delta_r": 1, "delta_s": 2, "delta_b": 3}


def _f(x, tau, params=PP):
    return paper_rhs(0.0, x, tau, params)


def _d2(out, a, b, params=PP):
    """Mixed central difference d^2 x_dot[out] / (d x_a d x_b) (exact for bilinear terms)."""

    def shift(da, db):
        x = X0.copy()
        x[IDX[a]] += da
        x[IDX[b]] += db
        return _f(x, TAU0, params)[OUT[out]]

    return (shift(H, H) - shift(H, -H) - shift(-H, H) + shift(-H, -H)) / (4 * H * H)


def _d1(out, name, *, state=True, x=X0, params=PP):
    if state:
        xp, xm = x.copy(), x.copy()
        xp[IDX[name]] += H
        xm[IDX[name]] -= H
        return (_f(xp, TAU0, params)[OUT[out]] - _f(xm, TAU0, params)[OUT[out]]) / (2 * H)
    tp, tm = TAU0.copy(), TAU0.copy()
    tp[TIN[name]] += H
    tm[TIN[name]] -= H
    return (_f(x, tp, params)[OUT[out]] - _f(x, tm, params)[OUT[out]]) / (2 * H)


# Denominators with the dotted (added-mass) coefficients; the printed undotted symbols
# would be the drag derivatives Yv = -0.1, Zw = -0.3, Kp = -0.011, Nr = -0.016.
DEN = dict(
    u=M_KG - R3 * -7.6e-3,
    v=M_KG - R3 * -0.055,
    w=M_KG - R3 * -0.24,
    p=IX - R5 * -1e-3,
    q=IY - R5 * -0.017,
    r=IZ - R5 * -3.4e-3,
)


def test_dotted_added_mass_in_every_denominator():
    u = X0[0]
    assert _d1("u", "T", state=False) == pytest.approx(1.0 / DEN["u"], rel=1e-9)
    assert _d2("v", "u", "r") == pytest.approx((R3 * 0.03 - M_KG) / DEN["v"], rel=1e-7)
    assert _d2("w", "u", "q") == pytest.approx((R3 * -0.14 + M_KG) / DEN["w"], rel=1e-7)
    x_level = X0.copy()
    x_level[9:11] = 0.0
    assert _d1("p", "phi", x=x_level) == pytest.approx(Z_CB * B_N / DEN["p"], rel=1e-6)
    assert _d1("q", "delta_s", state=False) == pytest.approx(R3 * u * u * -0.041 / DEN["q"], rel=1e-9)
    assert _d1("r", "delta_r", state=False) == pytest.approx(R3 * u * u * -0.013 / DEN["r"], rel=1e-9)
    # the printed "(I_z - r5 N_r)" would be 3.3 % larger: the test resolves it
    assert abs((IZ - R5 * -0.016) / DEN["r"] - 1.0) > 0.03


def test_6b_uses_Ywp_and_Yv():
    assert _d2("v", "w", "p") == pytest.approx((R3 * 0.23 + M_KG) / DEN["v"], rel=1e-7)  # not "Y_vp"
    assert _d2("v", "v", "p") == pytest.approx(0.0, abs=1e-9)
    assert _d2("v", "u", "v") == pytest.approx(R2 * -0.1 / DEN["v"], rel=1e-7)  # Y_uv -> Y_v


def test_6c_uses_Zw_and_Newton_Euler_signs():
    assert _d2("w", "u", "w") == pytest.approx(R2 * -0.3 / DEN["w"], rel=1e-7)  # Z_uw -> Z_w
    assert _d2("w", "v", "p") == pytest.approx((R3 * -0.048 - M_KG) / DEN["w"], rel=1e-7)  # -m v p


def test_6d_has_the_rigid_body_term_Iy_minus_Iz():
    iy = 14000.0  # only visible when Iy != Iz
    rb = dataclasses.replace(PAPER.rigid_body, Iy_kg_m2=iy)
    params = paper_params(dataclasses.replace(PAPER, rigid_body=rb), ENV)
    assert _d2("p", "q", "r", params) == pytest.approx((R5 * 0.017 + iy - IZ) / DEN["p"], rel=1e-7)
    assert _d2("p", "q", "r") == pytest.approx(R5 * 0.017 / DEN["p"], rel=1e-7)


def test_6e_uses_Muw_Mds_and_two_Mdb():
    u = X0[0]
    assert _d2("q", "u", "w") == pytest.approx(R3 * 0.1 / DEN["q"], rel=1e-7)  # r3 Muw u w
    assert _d2("q", "v", "w") == pytest.approx(0.0, abs=1e-9)  # not M_vw v w
    assert _d1("q", "delta_b", state=False) == pytest.approx(2 * R3 * u * u * 3.5e-3 / DEN["q"], rel=1e-9)
    # delta_b = -delta_s: fin moment r3 u^2 (Mds - 2 Mdb) delta_s
    tp, tm = TAU0.copy(), TAU0.copy()
    tp[2:4] += (H, -H)
    tm[2:4] -= (H, -H)
    slope = (_f(X0, tp)[4] - _f(X0, tm)[4]) / (2 * H)
    assert slope == pytest.approx(R3 * u * u * (-0.041 - 2 * 3.5e-3) / DEN["q"], rel=1e-9)
    assert _d2("q", "p", "r") == pytest.approx((R5 * 5e-3 + IZ - IX) / DEN["q"], rel=1e-7)  # +(Iz - Ix) p r


def test_6f_uses_Npq():
    assert _d2("r", "p", "q") == pytest.approx((R5 * -0.021 + IX - IY) / DEN["r"], rel=1e-7)
    assert _d2("r", "u", "v") == pytest.approx(R3 * -7.4e-3 / DEN["r"], rel=1e-7)
    assert _d2("r", "u", "r") == pytest.approx(R4 * -0.016 / DEN["r"], rel=1e-7)

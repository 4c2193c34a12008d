"""Local quadratic Lyapunov function of the corrected law (analysis/lyapunov_local.py).

Proven part: P solves the scaled Lyapunov equation and is positive definite (corrected) or not
(printed).  Sampled part: the reported sublevel set {V <= c} has V' < 0 on fresh seeded samples,
it is not grossly underestimated (a point with V' >= 0 lies just outside), the Sec. IV initial
error lies far outside it, and V decreases along the Sec. IV run.  Numbers: docs/controller.md,
"Local Lyapunov function for `corrected`".
"""

import math

import numpy as np
import pytest

from auvtrack.analysis.lyapunov_local import (
    ERROR_SCALE,
    estimate_region,
    guard_level,
    level_set_maximum,
    local_lyapunov,
    lyapunov_along_run,
    lyapunov_derivative,
    sample_sublevel_set,
)
from auvtrack.analysis.reproduction import SECTION_IV_INITIAL_ERROR, run_section_iv
from auvtrack.analysis.trim import steady_helix, straight_line
from auvtrack.control import ParameterError, gains_record, load_gains, perturb_vehicle
from auvtrack.errors import ConfigError
from auvtrack.models.paper import STATE_LABELS, paper_params
from auvtrack.vehicles import load_environment, load_vehicle

VEH = load_vehicle()
ENV = load_environment()
P = paper_params(VEH, ENV)
C10 = paper_params(perturb_vehicle(VEH, ParameterError()), ENV)
G = gains_record(load_gains())
CORRECTED, PRINTED = 1, 0

CASES = {
    ("helix", "exact"): (steady_helix(P), P),
    ("helix", "+10%"): (steady_helix(P), C10),
    ("line", "exact"): (straight_line(P), P),
    ("line", "+10%"): (straight_line(P), C10),
}


@pytest.fixture(scope="module")
def estimates():
    out = {}
    for key, (ref, C) in CASES.items():
        lf = local_lyapunov(ref, P, C, G, CORRECTED)
        out[key] = (lf, estimate_region(lf, ref, P, C, G, CORRECTED, seed=0))
    return out


@pytest.mark.parametrize("key", list(CASES))
def test_lyapunov_matrix_is_spd_and_solves_the_equation(key):
    ref, C = CASES[key]
    lf = local_lyapunov(ref, P, C, G, CORRECTED)
    Ps, As = lf.P_scaled, lf.A_scaled
    np.testing.assert_array_equal(Ps, Ps.T)
    assert lf.positive_definite and np.linalg.eigvalsh(Ps)[0] > 0.05
    np.testing.assert_allclose(As.T @ Ps + Ps @ As, -np.eye(12), rtol=0, atol=1e-9)
    # physical P is the same quadratic form: V(e) = s^T P_s s with s = e / D
    e = np.random.default_rng(3).standard_normal(12) * ERROR_SCALE
    s = e / ERROR_SCALE
    assert lf.value(e) == pytest.approx(s @ Ps @ s, rel=1e-12)
    assert lf.linear_decay_rate == pytest.approx(1.0 / np.linalg.eigvalsh(Ps)[-1], rel=1e-12)
    assert lf.eigenvalues[0].real < -0.18


@pytest.mark.parametrize("ref_name", ["helix", "line"])
def test_printed_law_has_no_positive_definite_lyapunov_solution(ref_name):
    ref = steady_helix(P) if ref_name == "helix" else straight_line(P)
    lf = local_lyapunov(ref, P, P, G, PRINTED)
    assert lf.eigenvalues[0].real > 0.4  # the unstable lateral mode
    np.testing.assert_allclose(lf.A_scaled.T @ lf.P_scaled + lf.P_scaled @ lf.A_scaled, -np.eye(12), atol=1e-9)
    assert not lf.positive_definite
    assert np.linalg.eigvalsh(lf.P_scaled)[0] < -100.0  # inertia theorem: a negative eigenvalue
    with pytest.raises(ConfigError, match="not positive definite"):
        estimate_region(lf, ref, P, P, G, PRINTED)


@pytest.mark.parametrize("key", list(CASES))
def test_reported_sublevel_set(estimates, key):
    ref, C = CASES[key]
    lf, reg = estimates[key]
    # pinned numbers (docs/controller.md)
    assert reg.limited_by == "dV"
    assert 1.08 < reg.c_dV < 1.14
    assert reg.c == pytest.approx(0.9 * reg.c_dV)  # the documented 10 % safety margin below c_dV
    assert 8.3 < reg.c_guard < 8.5
    assert 0.002 < reg.decay_rate <= lf.linear_decay_rate and reg.max_dV_on_set < 0
    # fresh samples inside the reported set (other seed than the estimate): V' < 0 everywhere
    E = sample_sublevel_set(lf, reg.c, 800, seed=12345)
    assert np.all(lf.values(E) <= reg.c * (1 + 1e-12))
    vd = lyapunov_derivative(lf, E, ref, P, C, G, CORRECTED)
    assert np.all(vd < 0)
    assert np.all(-vd >= reg.decay_rate * lf.values(E) * 0.9)
    # uniform samples alone would miss a 3x overestimate; the local maximisation from an independent
    # seed does not: on V = c the largest V' found is negative, on V = 1.2 c it is not
    kw = dict(seed=777, maxiter=50, n_starts=8)
    assert level_set_maximum(lf, reg.c, ref, P, C, G, CORRECTED, **kw)[0] < 0
    assert level_set_maximum(lf, 1.2 * reg.c, ref, P, C, G, CORRECTED, **kw)[0] >= 0
    # ... and the set is not grossly underestimated: at c_dV = c / 0.9 there is a point with V' >= 0
    assert lf.value(reg.worst_error) == pytest.approx(reg.c_dV, rel=1e-9)
    assert lyapunov_derivative(lf, reg.worst_error, ref, P, C, G, CORRECTED)[0] >= 0
    # the guard level is exact: the nearest surge-guard point has V = c_guard (when it binds) or more
    Pinv = np.linalg.inv(lf.P)
    b = lf.steady_state[0] - 0.2
    e_u = -b * Pinv[:, 0] / Pinv[0, 0]  # minimiser of V on u = 0.2
    assert lf.value(e_u) >= guard_level(lf, G) * (1 - 1e-9)
    # the Sec. IV initial error is far outside (V about 200 x c)
    V0 = lf.value(ref.state0 + SECTION_IV_INITIAL_ERROR - lf.steady_state)
    assert V0 > 150 * reg.c


def test_scaling_sensitivity_per_state_type():
    """With 0.1 m/s, 2 deg/s, 0.3 m, 2 deg per state type the set is larger, Sec. IV still outside."""
    D = np.array([0.1] * 3 + [math.radians(2)] * 3 + [0.3] * 3 + [math.radians(2)] * 3)
    ref, C = CASES[("helix", "+10%")]
    lf = local_lyapunov(ref, P, C, G, CORRECTED, scale=D)
    reg = estimate_region(lf, ref, P, C, G, CORRECTED, seed=0)
    assert 4.1 < reg.c_dV < 4.4 and reg.decay_rate > 0.02
    assert lf.value(ref.state0 + SECTION_IV_INITIAL_ERROR - lf.steady_state) > 10 * reg.c


def test_V_decreases_along_the_section_iv_run(estimates):
    """Measured: with 30 deg saturation, V never rises (beyond round-off) and enters the set at ~17 s."""
    lf, reg = estimates[("helix", "+10%")]
    ts, summary = run_section_iv("corrected", with_claims=False)
    assert summary["status"] == "ok"
    X = np.column_stack([ts[s] for s in STATE_LABELS])
    R = np.column_stack([ts[f"{s}_ref"] for s in STATE_LABELS])
    run = lyapunov_along_run(lf, ts["t"], X, R, c=reg.c)
    assert run.V_initial == pytest.approx(206.4, rel=1e-3)
    assert run.monotone_from_s == 0.0 and run.n_rises == 0
    assert 15.0 < run.enters_set_s < 19.0 and run.stays_in_set
    assert run.V_final < 0.05 * reg.c

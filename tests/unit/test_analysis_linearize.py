"""Closed-loop linearisation about trims: exact trims, co-moving reduction, eigenvalues."""

import numpy as np
import pytest

from auvtrack.analysis.linearize import comoving_rhs, linearise, transition_exponents
from auvtrack.analysis.trim import printed_helix, steady_helix, straight_line
from auvtrack.control import BacksteppingController
from auvtrack.control.gains import gains_record, load_gains
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.vehicles import load_environment, load_vehicle

P = paper_params(load_vehicle(), load_environment())
G = gains_record(load_gains())


def test_steady_helix_is_a_trim_of_model_6_and_close_to_56():
    h = steady_helix(P)
    s, sd, ff = h.at(0.0)
    np.testing.assert_allclose(paper_rhs(0, s, ff, P), sd, atol=1e-10)
    # printed (56g-l) to their printed digits (u, v, r); roll differs
    # (docs/errata.md section 3: (56d) is not consistent)
    assert s[0] == pytest.approx(1.431, abs=5e-4)
    assert s[1] == pytest.approx(-0.0448, abs=5e-5)
    assert s[5] == pytest.approx(0.0196, abs=5e-5)
    # the state at t is the screw image of the state at 0: derivative matches finite differences
    sp, _, _ = h.at(1e-4)
    sm, _, _ = h.at(-1e-4)
    np.testing.assert_allclose((sp - sm) / 2e-4, sd, atol=1e-8)


def test_comoving_field_vanishes_on_consistent_reference():
    for ref in (straight_line(P), steady_helix(P)):
        s, _, _ = ref.at(0.0)
        for v in (0, 1):
            assert np.max(np.abs(comoving_rhs(s, ref, P, P, G, v))) < 1e-12


def test_printed_law_has_an_unstable_lateral_eigenvalue():
    """Printed law: a real eigenvalue ~ +0.45 1/s in the lateral (v, p, r, y, phi, psi) block."""
    r = linearise(straight_line(P), P, P, G, 0)
    assert r.eigenvalues[0].real == pytest.approx(0.449, abs=2e-3) and abs(r.eigenvalues[0].imag) < 1e-9
    lat = [1, 3, 5, 7, 9, 11]
    lon = [0, 2, 4, 6, 8, 10]
    assert np.max(np.abs(r.A[np.ix_(lon, lat)])) < 1e-9  # planes decouple on the straight line
    assert np.max(np.linalg.eigvals(r.A[np.ix_(lon, lon)]).real) < -0.18  # longitudinal plane is stable
    assert np.max(np.linalg.eigvals(r.A[np.ix_(lat, lat)]).real) > 0.4


def test_corrected_law_is_locally_exponentially_stable_on_helix_with_errors():
    from auvtrack.control.perturb import ParameterError, perturb_vehicle

    v = load_vehicle()
    for err in (ParameterError(), ParameterError(signs="minus"), ParameterError(signs="random", seed=1)):
        C = paper_params(perturb_vehicle(v, err), load_environment())
        r = linearise(steady_helix(P), P, C, G, 1)
        assert r.residual < 1e-10 and r.max_real < -0.15
        rp = linearise(steady_helix(P), P, C, G, 0)
        assert rp.max_real > 0.3


def test_transition_exponents_confirm_comoving_eigenvalues():
    """Independent check of the co-moving reduction: simulated flow exponents = linearised ones."""
    h = steady_helix(P)
    for variant in ("printed", "corrected"):
        c = BacksteppingController(variant=variant)
        lam = transition_exponents(h, c, horizon=20.0)
        r = linearise(h, P, c.cparams, c.gains_record, c.variant_id)
        assert lam[0].real == pytest.approx(r.eigenvalues[0].real, abs=5e-3)


def test_printed_helix_reference_matches_56():
    s, sd, _ = printed_helix(P).at(0.0)
    assert s[9] == -6.71e-3 and s[10] == -0.211
    assert sd[11] == 0.02

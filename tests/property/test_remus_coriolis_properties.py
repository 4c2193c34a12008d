"""Coriolis skew-symmetry of the REMUS 100 matrices: nu . C(nu) nu = 0 (no work by Coriolis forces).

C = C_RB(p, q, r) + C_A(nu_r) with the eight C_A entries MSS zeroes, each part skew-symmetric
(Fossen's property of C derived from a symmetric M; zeroing entries in (i, j), (j, i) pairs keeps it).
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from auvtrack.models.remus100 import (
    remus100_coriolis,
    remus100_mass_matrices,
    remus100_params,
)
from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

PARAMS = remus100_params(load_fossen_matrix_vehicle())
MRB, MA = remus100_mass_matrices(PARAMS)

speeds = st.floats(-3.0, 3.0, allow_nan=False)
rates = st.floats(-1.0, 1.0, allow_nan=False)
nu6 = st.tuples(speeds, speeds, speeds, rates, rates, rates).map(np.array)


@settings(max_examples=200, deadline=None)
@given(nu6)
def test_coriolis_does_no_work(nu: np.ndarray):
    C = remus100_coriolis(PARAMS, MA, nu, nu)
    # nu . C nu is cubic in nu; rounding scales with |M| |nu|^3
    tol = 1e-14 * float(np.max(np.abs(MRB + MA))) * (1.0 + float(np.linalg.norm(nu))) ** 3
    assert abs(nu @ C @ nu) <= tol


@settings(max_examples=200, deadline=None)
@given(nu6, nu6)
def test_coriolis_is_skew_for_any_relative_velocity(nu: np.ndarray, nu_r: np.ndarray):
    C = remus100_coriolis(PARAMS, MA, nu, nu_r)
    np.testing.assert_allclose(C, -C.T, rtol=0, atol=1e-14 * max(1.0, float(np.max(np.abs(C)))))


def test_the_coriolis_force_is_not_trivially_zero():
    nu = np.array([1.5, 0.2, -0.1, 0.1, 0.2, -0.3])
    C = remus100_coriolis(PARAMS, MA, nu, nu)
    assert np.linalg.norm(C @ nu) > 1.0  # newtons: the property above is not vacuous


def test_the_zeroed_added_mass_entries_are_zero():
    nu = np.array([1.5, 0.2, -0.1, 0.1, 0.2, -0.3])
    C = remus100_coriolis(PARAMS, MA, np.zeros(6), nu)  # C_RB(0) = 0: C is C_A alone
    for i, j in ((4, 2), (4, 0), (5, 0), (5, 1)):
        assert C[i, j] == 0.0 and C[j, i] == 0.0
    assert C[1, 3] != 0.0 and C[2, 3] != 0.0 and C[3, 4] != 0.0  # the rest of C_A is present

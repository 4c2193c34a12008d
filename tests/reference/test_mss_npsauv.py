"""The full model against MSS ``npsauv.m``: 100 reference evaluations.

Source: ``tests/data/mss_npsauv_reference.csv`` (see ``tests/data/README.md``): GitHub
cybergalactic/MSS commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa, CRAFT/AUV/models/npsauv.m,
evaluated with GNU Octave 7.3.0 and written with %.17g.
Tolerance: relative error <= 1e-9 per entry, absolute 1e-12 where the reference is near zero.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from auvtrack.models.npsauv import (
    FULL_STATE_LABELS,
    NpsAuvModel,
    npsauv_params,
    npsauv_rhs,
    npsauv_speed,
)
from auvtrack.models.npsauv import npsauv_rhs_kernel as npsauv_rhs_into
from auvtrack.vehicles import load_environment, load_vehicle

CSV = Path(__file__).resolve().parents[1] / "data" / "mss_npsauv_reference.csv"
RTOL, ATOL = 1e-9, 1e-12

STATE_COLS = [
    "x_u",
    "x_v",
    "x_w",
    "x_p",
    "x_q",
    "x_r",
    "x_xpos",
    "x_ypos",
    "x_zpos",
    "x_phi",
    "x_theta",
    "x_psi",
    "x_delta_r",
    "x_delta_s",
    "x_delta_bp",
    "x_delta_bs",
    "x_n_p",
]
INPUT_COLS = ["ui_delta_r_cmd", "ui_delta_s_cmd", "ui_delta_bp_cmd", "ui_delta_bs_cmd", "ui_n_cmd"]
XDOT_COLS = ["xdot_" + c[2:] for c in STATE_COLS]


def _load():
    with CSV.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    X = np.array([[float(r[c]) for c in STATE_COLS] for r in rows])
    U = np.array([[float(r[c]) for c in INPUT_COLS] for r in rows])
    XD = np.array([[float(r[c]) for c in XDOT_COLS] for r in rows])
    S = np.array([float(r["U"]) for r in rows])
    return X, U, XD, S


X, UI, XDOT, SPEED = _load()


def _assert_matches(got, ref, what):
    err = np.abs(got - ref)
    bad = err > np.maximum(RTOL * np.abs(ref), ATOL)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        pytest.fail(
            f"{what}: row {k}, {XDOT_COLS[j]}: got {got[k, j]!r}, npsauv.m {ref[k, j]!r} "
            f"({bad.sum()} entries out of tolerance)"
        )


def test_reference_file_shape_and_coverage():
    assert X.shape == (100, 17) and UI.shape == (100, 5) and XDOT.shape == (100, 17)
    assert len(FULL_STATE_LABELS) == 17
    # the samples span the ranges stated in the README (so the test covers both signs of v..r)
    assert X[:, 0].min() >= 0.5 and X[:, 0].max() <= 3.0
    for j in range(1, 6):
        assert X[:, j].min() < 0.0 < X[:, j].max()


def test_numpy_twin_reproduces_npsauv_m():
    P = npsauv_params(load_vehicle("nps-auv-ii-mss"), load_environment("mss"))
    got = np.array([npsauv_rhs(0.0, x, u, P) for x, u in zip(X, UI)])
    _assert_matches(got, XDOT, "numpy npsauv_rhs")


def test_numba_kernel_reproduces_npsauv_m():
    P = npsauv_params()
    out = np.empty(17)
    got = np.empty_like(XDOT)
    for k in range(len(X)):
        status = npsauv_rhs_into(X[k], UI[k], P, out)
        assert status == 0
        got[k] = out
    _assert_matches(got, XDOT, "numba npsauv_rhs_into")


def test_model_object_defaults_reproduce_npsauv_m():
    model = NpsAuvModel()
    got = np.array([model.dynamics(0.0, x, u) for x, u in zip(X, UI)])
    _assert_matches(got, XDOT, "NpsAuvModel().dynamics")


def test_speed_output():
    got = np.array([npsauv_speed(x) for x in X])
    np.testing.assert_allclose(got, SPEED, rtol=1e-15, atol=0.0)


def test_sign_variant_corrected_does_not_reproduce_npsauv_m():
    """The CSV decides the npsauv.m signs: flipping them (variant "corrected") misses by O(1) in w_dot, q_dot."""
    P = npsauv_params(variant="corrected")
    got = np.array([npsauv_rhs(0.0, x, u, P) for x, u in zip(X, UI)])
    rel = np.abs(got - XDOT) / np.maximum(np.abs(XDOT), 1e-12)
    assert np.median(rel[:, 2]) > 1e-2 and np.median(rel[:, 4]) > 1e-2
    np.testing.assert_allclose(got[:, 6:], XDOT[:, 6:], rtol=1e-13)  # kinematics and actuators unchanged

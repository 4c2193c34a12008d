"""The REMUS 100 model against MSS ``remus100.m``: 100 reference evaluations, every output.

Source: ``tests/data/mss_remus100_reference.csv`` (see ``tests/data/README.md``): GitHub
cybergalactic/MSS commit 736a3d128ccd5ecb3736eba231bbf046de7bdafa, CRAFT/AUV/models/remus100.m
(revision 2025-06-09), ``[xdot, U] = remus100(x, ui, Vc, betaVc, w_c)`` evaluated with GNU Octave
7.3.0 and written with %.17g.
Tolerance: relative error <= 1e-9 per entry (absolute 1e-12 where the reference is near zero).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.models.remus100 import (
    REMUS_STATE_LABELS,
    remus100_dynamics,
    remus100_params,
    remus100_rhs_batch,
)
from auvtrack.vehicles.fossen_matrix import load_fossen_matrix_vehicle

CSV = Path(__file__).resolve().parents[1] / "data" / "mss_remus100_reference.csv"
RTOL, ATOL = 1e-9, 1e-12
_NAMES = ("u", "v", "w", "p", "q", "r", "xpos", "ypos", "zpos", "phi", "theta", "psi")
STATE_COLS = ["x_" + n for n in _NAMES]
XDOT_COLS = ["xdot_" + n for n in _NAMES]
INPUT_COLS = ["ui_delta_r", "ui_delta_s", "ui_n"]
CURRENT_COLS = ["Vc", "betaVc", "w_c"]


def _load() -> tuple[np.ndarray, ...]:
    with CSV.open(newline="") as fh:
        rows = list(csv.DictReader(fh))

    def block(cols: list[str]) -> np.ndarray:
        return np.array([[float(r[c]) for c in cols] for r in rows])

    return (block(STATE_COLS), block(INPUT_COLS), block(CURRENT_COLS), block(XDOT_COLS), block(["U"])[:, 0])


X, UI, CUR, XDOT, USPEED = _load()
PARAMS = remus100_params(load_fossen_matrix_vehicle("remus100-mss"))


def test_reference_file_shape_and_coverage():
    """The rows exercise every branch the issue names (else the comparison below proves less)."""
    assert X.shape == (100, 12) and XDOT.shape == (100, 12) and len(REMUS_STATE_LABELS) == 12
    fin_limit = math.radians(20.0)
    assert np.sum(np.abs(UI[:, 0]) > fin_limit) >= 5  # rudder saturated
    assert np.sum(np.abs(UI[:, 1]) > fin_limit) >= 5  # stern plane saturated
    assert np.sum(UI[:, 2] > 1525.0) >= 1  # shaft speed saturated
    assert np.sum(UI[:, 2] < 0.0) >= 5  # braking branch of the propeller
    assert np.sum(CUR[:, 0] == 0.0) >= 20 and np.sum(CUR[:, 0] > 0.0) >= 50
    assert np.sum(CUR[:, 2] != 0.0) >= 50  # vertical current
    # cross-flow Reynolds number Re = |(v_r, w_r)| L 1e6 on both sides of the kappa switch (2e5)
    v_r = X[:, 1] - CUR[:, 0] * np.sin(CUR[:, 1] - X[:, 11])
    w_r = X[:, 2] - CUR[:, 2]
    Re = np.hypot(v_r, w_r) * 1.6e6
    assert np.sum(Re < 2e5) >= 10 and np.sum(Re > 3e5) >= 10


@pytest.mark.parametrize("compiled", [False, True], ids=["numpy", "numba"])
@pytest.mark.parametrize("k", range(100))
def test_row_matches_mss(k: int, compiled: bool):
    xdot, U = remus100_dynamics(X[k], UI[k], PARAMS, *CUR[k], compiled=compiled)
    np.testing.assert_allclose(xdot, XDOT[k], rtol=RTOL, atol=ATOL)
    assert U == pytest.approx(USPEED[k], rel=RTOL, abs=ATOL)


def test_batch_kernel_matches_mss():
    XD = np.empty((100, 12))
    U = np.empty(100)
    remus100_rhs_batch(X, UI, PARAMS, CUR[:, 0].copy(), CUR[:, 1].copy(), CUR[:, 2].copy(), XD, U)
    np.testing.assert_allclose(XD, XDOT, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(U, USPEED, rtol=RTOL, atol=ATOL)

"""The ALOS path-following building blocks against MSS (GNC/*.m at 736a3d1) evaluated in GNU Octave.

Reference data: tests/data/mss_{los_observer,ref_model,integral_smc_heading,alos3d}.csv (provenance in
tests/data/README.md).  Our functions are independent implementations of the same equations, so
agreement to ~1e-12 is a cross-check of two codes, not of one code with itself.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auvtrack.control.autopilots import ismc_heading, ref_model
from auvtrack.control.guidance import Alos3dGuidanceParams, alos3d_guidance, check_waypoints, los_observer

DATA = Path(__file__).resolve().parents[1] / "data"
DEMO_WAYPOINTS = np.array(
    [[0, 0, 0], [-20, 200, 10], [-100, 600, 100], [0, 950, 100], [200, 1300, 50], [200, 1800, 50], [400, 2200, 50]],
    dtype=float,
)  # SIMremus100.m


def _table(name: str) -> dict[str, np.ndarray]:
    path = DATA / name
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def test_los_observer_matches_mss() -> None:
    t = _table("mss_los_observer.csv")
    assert t["angle"].size == 200
    for i in range(t["angle"].size):
        a, r = los_observer(t["angle"][i], t["rate"][i], t["command"][i], t["h"][i], t["K_f"][i])
        assert a == pytest.approx(t["angle_next"][i], rel=1e-12, abs=1e-12)
        assert r == pytest.approx(t["rate_next"][i], rel=1e-12, abs=1e-12)


def test_ref_model_matches_mss() -> None:
    t = _table("mss_ref_model.csv")
    saturated = 0
    for i in range(t["x_d"].size):
        out = ref_model(
            t["x_d"][i],
            t["v_d"][i],
            t["a_d"][i],
            t["x_ref"][i],
            t["v_max"][i],
            t["zeta_d"][i],
            t["w_d"][i],
            t["h"][i],
            bool(t["euler_angle"][i]),
        )
        ref = (t["x_d_next"][i], t["v_d_next"][i], t["a_d_next"][i])
        assert out == pytest.approx(ref, rel=1e-12, abs=1e-12)
        saturated += abs(ref[1]) == t["v_max"][i]
    assert saturated > 0  # the velocity limit is exercised


def test_integral_smc_heading_matches_mss_over_sequences() -> None:
    t = _table("mss_integral_smc_heading.csv")
    seqs = np.unique(t["sequence"])
    assert seqs.size == 4
    for s in seqs:
        rows = np.flatnonzero(t["sequence"] == s)
        integral = 0.0  # MSS clears the persistent integral before each sequence
        for i in rows:
            delta, integral = ismc_heading(
                t["psi"][i],
                t["r"][i],
                t["psi_d"][i],
                t["r_d"][i],
                t["a_d"][i],
                integral,
                t["K_d"][i],
                t["K_sigma"][i],
                t["lambda"][i],
                t["phi_b"][i],
                t["K_nomoto"][i],
                t["T_nomoto"][i],
                t["h"][i],
            )
            assert delta == pytest.approx(t["delta"][i], rel=1e-11, abs=1e-11)


@pytest.mark.parametrize("sequence", [0, 1])
def test_alos3d_matches_mss_along_the_demo_waypoints(sequence: int) -> None:
    t = _table("mss_alos3d.csv")
    rows = np.flatnonzero(t["sequence"] == sequence)
    i0 = rows[0]
    p = Alos3dGuidanceParams(
        lookahead_horizontal_m=t["Delta_h"][i0],
        lookahead_vertical_m=t["Delta_v"][i0],
        adaptation_gain_horizontal=t["gamma_h"][i0],
        adaptation_gain_vertical=t["gamma_v"][i0],
        estimate_limit_rad=t["M_theta"][i0],
        projection_margin_rad=0.001,
        switch_radius_m=t["R_switch"][i0],
    )
    path = check_waypoints(DEMO_WAYPOINTS, p.switch_radius_m)
    h = t["h"][i0]
    k, alpha, beta = 0, 0.0, 0.0
    visited = {0}
    for i in rows:
        psi_ref, theta_ref, y_e, z_e, k, alpha_next, beta_next = alos3d_guidance(
            t["x"][i], t["y"][i], t["z"][i], path.points, k, alpha, beta, p, h
        )
        assert (psi_ref, theta_ref) == pytest.approx((t["psi_ref"][i], t["theta_ref"][i]), abs=1e-12)
        assert (y_e, z_e) == pytest.approx((t["y_e"][i], t["z_e"][i]), abs=1e-9)
        assert (alpha, beta) == pytest.approx((t["alpha_c_hat"][i], t["beta_c_hat"][i]), abs=1e-12)
        # our smooth projection and MSS's hard stop differ only in the band M < |estimate| < M + 0.001:
        # the reference data never lands there (see alos_projection)
        for est in (alpha_next, beta_next):
            assert not (p.estimate_limit_rad < abs(est) < p.estimate_limit_rad + 0.001)
        alpha, beta = alpha_next, beta_next
        visited.add(k)
    assert visited == set(range(7))  # every waypoint became active
    if sequence == 1:  # the high-gain set drives the estimates into the projection
        limit = t["M_theta"][i0]
        assert np.max(np.abs(t["alpha_c_hat"][rows])) > limit or np.max(np.abs(t["beta_c_hat"][rows])) > limit
        assert math.isfinite(alpha) and abs(alpha) < 3.0

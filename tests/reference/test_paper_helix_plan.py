"""The paper's helix (56a-c) and its printed reference (56d-l).

Source: Repoulias & Papadopoulos, "Three Dimensional Trajectory Control of Underactuated
AUVs", Sec. IV, eq. (56); docs/errata.md.  Tolerance: the printed digits
(each value is compared after rounding to the digits the paper prints).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from auvtrack.planning import Helix, builtin_scenario, plan
from auvtrack.vehicles import load_environment, load_vehicle

REPO = Path(__file__).resolve().parents[2]

# name -> (printed string, significant digits printed)
PRINTED = {
    "phi": ("-6.71e-3", 3),  # (56d) rad
    "theta": ("-0.211", 3),  # (56e) rad
    "psi_dot": ("0.02", 1),  # (56f) psi = 0.02 t (+ offset, docs/errata.md section 3)
    "u": ("1.431", 4),  # (56g) m/s
    "v": ("-0.0448", 3),  # (56h) m/s
    "w": ("0.436e-3", 3),  # (56i) m/s
    "p": ("4.19e-3", 3),  # (56j) rad/s
    "q": ("-0.131e-3", 3),  # (56k) rad/s
    "r": ("0.0196", 3),  # (56l) rad/s
}


def _round_sig(x: float, sig: int) -> float:
    if x == 0:
        return 0.0
    return round(x, sig - 1 - int(math.floor(math.log10(abs(x)))))


@pytest.fixture(scope="module")
def paper_ref():
    return builtin_scenario("paper-helix").plan(duration=20.0)


@pytest.fixture(scope="module")
def consistent_ref():
    return builtin_scenario("paper-helix").plan(mode="consistent", duration=20.0)


def _ours(ref) -> dict[str, float]:
    s, sd, _ = ref.at(7.3)
    lab = dict(zip(ref.state_labels, s))
    out = {k: float(lab[k]) for k in ("phi", "theta", "u", "v", "w", "p", "q", "r")}
    out["psi_dot"] = float(sd[11])
    return out


@pytest.mark.parametrize("name", list(PRINTED))
def test_56_reproduced_to_printed_digits(paper_ref, name):
    printed, sig = PRINTED[name]
    ours = _ours(paper_ref)[name]
    assert _round_sig(ours, sig) == pytest.approx(float(printed), rel=1e-12), (name, ours, printed)


def test_helix_is_56abc(paper_ref):
    t = paper_ref.t
    np.testing.assert_allclose(paper_ref.signal("x"), 70 * np.cos(0.02 * t), atol=1e-12)
    np.testing.assert_allclose(paper_ref.signal("y"), 70 * np.sin(0.02 * t), atol=1e-12)
    np.testing.assert_allclose(paper_ref.signal("z"), 0.3 * t, atol=1e-12)


def test_heading_offset_is_computed_not_copied(paper_ref):
    """psi_R = pi/2 + offset + 0.02 t (docs/errata.md section 3 on (56f));
    offset from R = Rz(chi) Ry(gamma) Rz(-beta)."""
    U = math.hypot(1.4, 0.3)
    v = paper_ref.signal("v")[0]
    beta = math.asin(v / U)
    gamma = -math.atan2(0.3, 1.4)
    offset = math.atan2(-math.sin(beta), math.cos(gamma) * math.cos(beta))
    assert 0.03 < offset < 0.033
    np.testing.assert_allclose(paper_ref.signal("psi"), math.pi / 2 + offset + 0.02 * paper_ref.t, atol=1e-12)
    assert paper_ref.report.heading_offset_rad == pytest.approx(offset, abs=1e-12)
    # closed forms of the sideslip-only construction for the other two angles
    assert paper_ref.signal("phi")[0] == pytest.approx(
        math.atan2(-math.sin(gamma) * math.sin(beta), math.cos(gamma)), abs=1e-14
    )
    assert paper_ref.signal("theta")[0] == pytest.approx(math.asin(math.sin(gamma) * math.cos(beta)), abs=1e-14)


def test_v_w_satisfy_steady_6b_6c_from_raw_coefficients(paper_ref):
    """(6b), (6c) with v_dot = w_dot = 0, written from the nondimensional data (not paper_params)."""
    veh = load_vehicle("nps-auv-ii-paper")
    rho = load_environment("paper").density_kg_m3
    assert rho == 1000.0
    h, L, m = veh.hydro, veh.rigid_body.length_m, veh.rigid_body.mass_kg
    r2, r3 = rho / 2 * L**2, rho / 2 * L**3
    s = dict(zip(paper_ref.state_labels, paper_ref.state[0]))
    u, v, w, p, q, r = (s[k] for k in "uvwpqr")
    f6b = (r3 * h["Yr"] - m) * u * r + (r3 * h["Ywp"] + m) * w * p + r2 * h["Yv"] * u * v
    f6c = (r3 * h["Zq"] + m) * u * q + (r3 * h["Zvp"] - m) * v * p + r2 * h["Zw"] * u * w
    assert abs(f6b) < 1e-10 and abs(f6c) < 1e-10
    # |nu_1| = |c'|: the paper's "equality of the total AUV velocity and the trajectory velocity"
    assert math.sqrt(u * u + v * v + w * w) == pytest.approx(math.hypot(1.4, 0.3), rel=1e-14)


def test_paper_mode_residuals_are_reported_not_hidden(paper_ref):
    """(4), (6b), (6c) hold; (2) misses by the ignored attack angle (about |w|); (6d) by the geometric roll."""
    res = paper_ref.report.residuals
    for eq in ("4", "6a", "6b", "6c", "6e", "6f"):
        assert res[eq] < 1e-12, (eq, res[eq])
    w = paper_ref.signal("w")[0]
    assert res["2"] == pytest.approx(abs(w), rel=0.05)
    assert res["6d"] > 1e-4


def test_consistent_helix(consistent_ref, paper_ref):
    res = consistent_ref.report.residuals
    assert max(res.values()) < 1e-8
    # trim: body velocities and attitude constant; roll differs from the geometric one
    # (docs/errata.md section 3 on (56d))
    for k in ("u", "v", "w", "p", "q", "r", "phi", "theta"):
        sig = consistent_ref.signal(k)
        assert np.ptp(sig) < 1e-10, k
    phi_c, phi_p = consistent_ref.signal("phi")[0], paper_ref.signal("phi")[0]
    assert abs(phi_c - phi_p) > 1e-3
    # (6d) at trim: 0 = r5 Kqr q r + r4 Kp u p + z_CB cos(theta) sin(phi) B
    veh = load_vehicle("nps-auv-ii-paper")
    L, rho = veh.rigid_body.length_m, 1000.0
    s = dict(zip(consistent_ref.state_labels, consistent_ref.state[0]))
    f6d = (
        rho / 2 * L**5 * veh.hydro["Kqr"] * s["q"] * s["r"]
        + rho / 2 * L**4 * veh.hydro["Kp"] * s["u"] * s["p"]
        + veh.rigid_body.z_cb_m * veh.rigid_body.buoyancy_N * math.cos(s["theta"]) * math.sin(s["phi"])
    )
    assert abs(f6d) < 1e-9
    # psi rate is still the helix rate
    np.testing.assert_allclose(consistent_ref.state_dot[:, 11], 0.02, atol=1e-12)


def test_plan_entry_point_defaults_match_builtin():
    ref = plan(Helix(radius_m=70, angular_rate_rad_s=0.02, z_rate_m_s=0.3), duration=10.0, dt=0.5)
    ref_b = builtin_scenario("paper-helix").plan(duration=10.0, dt=0.5)
    np.testing.assert_array_equal(ref.state, ref_b.state)
    np.testing.assert_array_equal(ref.feedforward, ref_b.feedforward)


def _doc_table() -> dict[str, tuple[str, str]]:
    text = (REPO / "docs" / "planning.md").read_text(encoding="utf-8")
    block = text.split("<!-- table56:start -->")[1].split("<!-- table56:end -->")[0]
    rows = {}
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 5 and re.match(r"^\(56[a-z]\)$", cells[0]):
            rows[cells[1].strip("`")] = (cells[3], cells[4])
    return rows


def test_documented_table_is_pinned(paper_ref, consistent_ref):
    """docs/planning.md's (56) table: 'ours' columns equal the planner's values to the digits shown."""
    rows = _doc_table()
    assert set(rows) == set(PRINTED)
    ours_p, ours_c = _ours(paper_ref), _ours(consistent_ref)
    for name, (paper_cell, consistent_cell) in rows.items():
        for cell, ours in ((paper_cell, ours_p[name]), (consistent_cell, ours_c[name])):
            shown = float(cell)
            digits = len(re.sub(r"[^0-9]", "", cell.split("e")[0]).lstrip("0"))
            assert _round_sig(ours, digits) == pytest.approx(shown, rel=1e-12), (name, cell, ours)

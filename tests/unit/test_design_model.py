"""The model-(6) design-model fit (issue #12 item 3): exact on model (6), faithful on the NPS plant."""

from __future__ import annotations

import math
import re
import tomllib
from importlib import resources

import numpy as np
import pytest

from auvtrack.analysis.design_model import (
    DesignEnvelope,
    coefficient_comparison,
    design_vehicle_toml,
    fit_design_model,
    write_design_vehicle,
)
from auvtrack.errors import ConfigError
from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.vehicles import load_environment, load_fossen_matrix_vehicle, load_vehicle
from auvtrack.vehicles.coefficients import PAPER_MODEL_COEFFICIENTS


@pytest.fixture(scope="module")
def paper():
    return load_vehicle("nps-auv-ii-paper")


@pytest.fixture(scope="module")
def self_fit(paper):
    return fit_design_model(paper, envelope=DesignEnvelope(n_samples=600), seed=3)


def test_fit_of_model_6_to_itself_recovers_the_paper_coefficients(self_fit, paper):
    rows = coefficient_comparison(self_fit, paper)
    assert [r["coefficient"] for r in rows] == list(PAPER_MODEL_COEFFICIENTS)
    worst = max(r["relative_difference"] for r in rows)
    assert worst < 1e-9, worst
    for eq in self_fit.report["equations"].values():
        assert eq["relative_residual"] < 1e-9
    for dof in self_fit.report["accelerations"].values():
        assert dof["relative"] < 1e-9


def test_fitted_vehicle_is_a_model_6_vehicle_with_the_plants_rigid_body(self_fit, paper):
    v = self_fit.vehicle
    assert v.family == "paper6"
    assert v.rigid_body.mass_kg == paper.rigid_body.mass_kg
    assert v.rigid_body.z_cb_m == paper.rigid_body.z_cb_m
    # its model (6) gives the same accelerations as the original at a state off the samples
    x = np.array([1.7, 0.05, -0.03, 0.02, -0.01, 0.03, 0, 0, 0, 0.1, -0.05, 0.3])
    tau = np.array([300.0, 0.1, -0.05, 0.05])
    env = load_environment("paper")
    a = paper_rhs(0.0, x, tau, paper_params(v, env))
    b = paper_rhs(0.0, x, tau, paper_params(paper, env))
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def test_user_design_vehicle_toml_round_trip(self_fit, tmp_path):
    path = tmp_path / "mine.toml"
    write_design_vehicle(self_fit, path, name="my-design")
    loaded = load_vehicle(path)
    assert loaded.name == "my-design" and loaded.family == "paper6"
    assert dict(loaded.hydro) == dict(self_fit.vehicle.hydro)  # repr of floats round-trips exactly
    assert loaded.rigid_body.Iy_kg_m2 == self_fit.vehicle.rigid_body.Iy_kg_m2
    assert math.isclose(loaded.actuators.fin_limit_rad, self_fit.vehicle.actuators.fin_limit_rad, rel_tol=1e-15)
    data = tomllib.loads(path.read_text())
    for table in ("vehicle", "rigid_body", "hydrodynamics", "actuators"):
        assert data[table]["source"]


@pytest.fixture(scope="module")
def nps_corrected():
    return fit_design_model(load_vehicle("nps-auv-ii-mss"), variant="corrected", seed=0)


def test_nps_fit_comes_close_to_the_paper_set(nps_corrected, paper):
    """The paper's coefficients are the Healey-Lienard ones of the plant: the fit lands near them.

    Added masses come from the plant's mass matrix (same data: exact).  The fitted terms absorb what
    model (6) lacks (cross-flow drag, the thrust-reduction terms, Ydr, Zds, ...), measured here
    with the Newton-Euler ('corrected') rigid body.
    """
    rows = {r["coefficient"]: r for r in coefficient_comparison(nps_corrected, paper)}
    for name in ("Xudot", "Yvdot", "Zwdot", "Kpdot", "Mqdot", "Nrdot"):
        assert rows[name]["relative_difference"] < 1e-12
    # the control and the main damping/lift terms within 2 %
    for name in ("Mds", "Mdb", "Ndr", "Muw", "Muq", "Kp", "Npq", "Nv", "Zq", "Kqr", "Yr"):
        assert rows[name]["relative_difference"] < 0.02, rows[name]
    # the crossflow-drag-affected ones within 15 %; none has the wrong sign
    assert max(r["relative_difference"] for r in rows.values()) < 0.15
    assert all(np.sign(r["fitted"]) == np.sign(r["reference"]) for r in rows.values())


def test_report_is_complete_and_honest(nps_corrected):
    rep = nps_corrected.report
    assert rep["n_fit"] + rep["n_holdout"] == rep["envelope"]["n_samples"]
    assert set(rep["equations"]) == {"6a", "6b", "6c", "6d", "6e", "6f"}
    assert set(rep["accelerations"]) == set("uvwpqr")
    for e in rep["equations"].values():
        assert 0.0 < e["relative_residual"] < 1.0  # the full plant is not model (6)
        assert np.isfinite(e["rms_residual"]) and e["condition_number"] < 100


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _same_numbers(written: str, shipped: str) -> None:
    """The fit writes the shipped file: the same text, and the same numbers to 1e-9 relative (the least squares'
    last bits differ between BLAS builds and CPUs: 5e-16 relative seen in session 6, not byte-equal)."""
    assert _NUMBER.sub("#", written) == _NUMBER.sub("#", shipped)
    a = [float(x) for x in _NUMBER.findall(written)]
    b = [float(x) for x in _NUMBER.findall(shipped)]
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-300)


def test_shipped_remus_design_file_is_what_the_fit_writes():
    fit = fit_design_model(load_fossen_matrix_vehicle("remus100-mss"))
    text = resources.files("auvtrack.vehicles.data").joinpath("remus100-design.toml").read_text()
    _same_numbers(design_vehicle_toml(fit, name="remus100-design"), text)
    rep = fit.report
    assert rep["equations"]["6e"]["not_excited"] == ["Mdb"]  # no bow planes on a REMUS 100
    shipped = load_vehicle("remus100-design")
    assert shipped.default_environment == "remus100"
    assert load_environment("remus100").density_kg_m3 == 1026.0


def test_shipped_nps_design_file_is_what_the_fit_writes():
    fit = fit_design_model(load_vehicle("nps-auv-ii-mss"))
    text = resources.files("auvtrack.vehicles.data").joinpath("nps-auv-ii-design.toml").read_text()
    _same_numbers(design_vehicle_toml(fit, name="nps-auv-ii-design"), text)


def test_bad_envelope_and_family_are_config_errors(paper):
    with pytest.raises(ConfigError, match="speed_m_s"):
        DesignEnvelope(speed_m_s=(2.0, 1.0))
    with pytest.raises(ConfigError, match="holdout"):
        DesignEnvelope(holdout_fraction=0.9)
    with pytest.raises(ConfigError, match="family"):
        fit_design_model(object())


def test_law_designed_on_the_derived_set_tracks_on_the_paper_plant():
    from auvtrack.analysis.design_validation import run_design_on_paper_plant

    fit = fit_design_model(load_vehicle("nps-auv-ii-mss"), envelope=DesignEnvelope(n_samples=1000))
    out = run_design_on_paper_plant(fit.vehicle, duration=60.0)
    assert out["status"] == "ok"
    # the Sec. IV initial position error is |(0.3, 0.3, 0.2)| = 0.47 m; it shrinks within 60 s
    assert out["final_position_error_m"] < 0.5 * math.sqrt(0.3**2 + 0.3**2 + 0.2**2)


def test_docs_vehicles_coefficient_table_is_the_fit(repo_root, paper):
    """docs/vehicles.md quotes the fitted sets; they are what the fit gives (regenerate with the fit, never edit)."""
    text = (repo_root / "docs" / "vehicles.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| `") and line.count("|") == 8]
    table = {r.split("|")[1].strip().strip("`"): [c.strip() for c in r.split("|")[2:8]] for r in rows}
    assert set(table) == set(PAPER_MODEL_COEFFICIENTS)
    fm = {r["coefficient"]: r for r in coefficient_comparison(fit_design_model(load_vehicle("nps-auv-ii-mss")), paper)}
    fc = fit_design_model(load_vehicle("nps-auv-ii-mss"), variant="corrected")
    fcr = {r["coefficient"]: r for r in coefficient_comparison(fc, paper)}
    fr = fit_design_model(load_fossen_matrix_vehicle("remus100-mss")).vehicle.hydro
    for k, cells in table.items():
        assert cells == [
            f"{paper.hydro[k]:.4g}",
            f"{fm[k]['fitted']:.4g}",
            f"{100 * fm[k]['relative_difference']:.1f} %",
            f"{fcr[k]['fitted']:.4g}",
            f"{100 * fcr[k]['relative_difference']:.1f} %",
            f"{fr[k]:.4g}",
        ], k

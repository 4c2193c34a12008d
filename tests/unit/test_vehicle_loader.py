"""Vehicle data files: shipped values, strict loading, typed errors naming file, key and expectation."""

import dataclasses
import math

import numpy as np
import pytest

from auvtrack.errors import ConfigError
from auvtrack.vehicles import load_environment, load_vehicle
from auvtrack.vehicles.coefficients import PAPER_MODEL_COEFFICIENTS

PAPER_TOML = """
[vehicle]
name = "test"
source = "test"
[rigid_body]
source = "test"
length_m = 5.3
mass_kg = 5454.54
weight_N = 53400.0
buoyancy_N = 53400.0
Ix_kg_m2 = 2038.0
Iy_kg_m2 = 13587.0
Iz_kg_m2 = 13587.0
r_g_m = [0.0, 0.0, 0.0]
r_b_m = [0.0, 0.0, -0.061]
[hydrodynamics]
source = "test"
Xudot = -7.6e-3
[actuators]
source = "test"
fin_limit_deg = 30.0
"""


def test_paper_vehicle_values_match_the_paper_and_notes(errata_paper_coefficients):
    v = load_vehicle("nps-auv-ii-paper")
    rb = v.rigid_body
    # Paper Sec. II.B: m = 5454.54 kg, Ix = 2038, Iy = Iz = 13587, L = 5.3 m;
    # Healey & Lienard / npsauv.m (docs/errata.md section 2): W = B = 53400 N, z_CB = -0.061 m
    assert (rb.mass_kg, rb.Ix_kg_m2, rb.Iy_kg_m2, rb.Iz_kg_m2, rb.length_m) == (5454.54, 2038.0, 13587.0, 13587.0, 5.3)
    assert rb.weight_N == rb.buoyancy_N == 53400.0
    assert rb.z_cb_m == pytest.approx(-0.061)
    assert set(PAPER_MODEL_COEFFICIENTS) <= set(v.hydro)
    assert dict(v.hydro) == errata_paper_coefficients  # docs/errata.md section 2 (tests/conftest.py)
    assert v.actuators.fin_limit_rad == pytest.approx(math.radians(30))


def test_environments_differ_as_documented():
    assert load_environment("paper").density_kg_m3 == 1000.0
    assert load_environment("mss").density_kg_m3 == 1025.0


def test_objects_are_frozen_and_arrays_read_only():
    v = load_vehicle()
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.name = "x"
    with pytest.raises(TypeError):
        v.hydro["Xudot"] = 0.0
    with pytest.raises(ValueError):
        v.rigid_body.r_b_m[2] = 0.0


def _write(tmp_path, text):
    p = tmp_path / "veh.toml"
    p.write_text(text)
    return p


def test_minimal_file_loads(tmp_path):
    v = load_vehicle(_write(tmp_path, PAPER_TOML))
    assert v.hydro["Xudot"] == -7.6e-3


@pytest.mark.parametrize(
    "old,new,pattern",
    [
        ("Xudot = -7.6e-3", "Xudott = -7.6e-3", r"unknown key 'Xudott' in|unknown key 'Xudott'"),
        ("mass_kg = 5454.54", "mass_kg = -5.0", r"mass_kg.*> 0"),
        ("length_m = 5.3", "length_m = 0.0", r"length_m.*> 0"),
        ("mass_kg = 5454.54", 'mass_kg = "heavy"', r"mass_kg.*must be a number"),
        ("mass_kg = 5454.54\n", "", r"missing key 'mass_kg'"),
        ("r_b_m = [0.0, 0.0, -0.061]", "r_b_m = [0.0, -0.061]", r"r_b_m.*3 numbers"),
        ("fin_limit_deg = 30.0", "fin_limit_deg = 120.0", r"fin_limit_deg.*maximum"),
        ("[actuators]", "[actuator]", r"missing key 'actuators'|unknown key 'actuator'"),
    ],
)
def test_malformed_files_raise_config_error_naming_file_and_key(tmp_path, old, new, pattern):
    p = _write(tmp_path, PAPER_TOML.replace(old, new))
    with pytest.raises(ConfigError, match=pattern) as info:
        load_vehicle(p)
    assert str(p) in str(info.value)


def test_invalid_toml_and_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="invalid TOML"):
        load_vehicle(_write(tmp_path, "[vehicle\nname="))
    with pytest.raises(ConfigError, match="file not found"):
        load_vehicle(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="unknown vehicle 'nps'"):
        load_vehicle("nps")


def test_non_positive_definite_inertia_is_rejected(tmp_path):
    text = PAPER_TOML.replace("Iz_kg_m2 = 13587.0", "Iz_kg_m2 = 13587.0\nIxy_kg_m2 = 9000.0")
    with pytest.raises(ConfigError, match="positive definite"):
        load_vehicle(_write(tmp_path, text))


def test_with_hydro_makes_a_variant():
    v = load_vehicle()
    w = v.with_hydro(Xudot=-1e-2)
    assert w.hydro["Xudot"] == -1e-2 and v.hydro["Xudot"] == -7.6e-3
    with pytest.raises(ConfigError, match="unknown hydrodynamic coefficient"):
        v.with_hydro(Xfoo=1.0)


def test_environment_current_override_and_limits():
    env = load_environment("paper", current_ned_m_s=[0.2, 0.0, 0.0])
    np.testing.assert_array_equal(env.current_ned_m_s, [0.2, 0.0, 0.0])
    with pytest.raises(ConfigError, match="exceeds 5 m/s"):
        load_environment("paper", current_ned_m_s=[20.0, 0.0, 0.0])
    with pytest.raises(ConfigError, match="unknown environment"):
        load_environment("sea")

"""Strict loading of Fossen matrix-form vehicle files (vehicles/data/remus100-mss.toml)."""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path

import pytest

from auvtrack.errors import ConfigError
from auvtrack.models.remus100 import Remus100Params, remus100_params
from auvtrack.vehicles.fossen_matrix import (
    FossenMatrixVehicle,
    builtin_fossen_matrix_vehicles,
    fossen_matrix_vehicle_from_dict,
    load_fossen_matrix_vehicle,
)

TEXT = resources.files("auvtrack.vehicles.data").joinpath("remus100-mss.toml").read_text(encoding="utf-8")
TABLES = ("environment", "hull", "added_mass", "damping", "propeller", "fins", "actuators")


def _data() -> dict:
    return tomllib.loads(TEXT)


def test_builtin_remus_values_from_remus100_m():
    v = load_fossen_matrix_vehicle("remus100-mss")
    assert isinstance(v, FossenMatrixVehicle) and v.family == "fossen-matrix"
    assert "remus100-mss" in builtin_fossen_matrix_vehicles()
    assert (v.length, v.diameter, v.rho, v.rho_rigid_body, v.rho_cross_flow) == (1.6, 0.19, 1026.0, 1025.0, 1025.0)
    assert (v.z_g, v.max_rpm) == (0.02, 1525.0)
    assert v.max_fin_rad == pytest.approx(math.radians(20.0), rel=1e-15)
    assert v.latitude_rad == pytest.approx(math.radians(63.446827), rel=1e-15)
    assert v.rudder_area == pytest.approx(2 * 0.00665, rel=1e-15)
    assert v.cross_flow_strips == 20


def test_every_table_has_a_source():
    v = load_fossen_matrix_vehicle()
    sources = dict(v.sources)
    assert set(sources) == set(TABLES)
    assert all("remus100.m" in s or "MSS" in s for s in sources.values())
    assert "736a3d1" in v.source


def test_params_built_by_field_name():
    v = load_fossen_matrix_vehicle()
    p = remus100_params(v)
    assert isinstance(p, Remus100Params)
    for name in Remus100Params._fields:
        assert getattr(p, name) == float(getattr(v, name))
    with pytest.raises(ConfigError, match="fossen-matrix"):
        remus100_params(object())


def test_round_trip_by_path(tmp_path: Path):
    f = tmp_path / "my-remus.toml"
    f.write_text(TEXT.replace('name = "remus100-mss"', 'name = "my-remus"'), encoding="utf-8")
    mine = load_fossen_matrix_vehicle(f)
    ref = load_fossen_matrix_vehicle()
    assert mine.name == "my-remus" and mine.path == str(f)
    assert remus100_params(mine) == remus100_params(ref)


@pytest.mark.parametrize("table", TABLES)
def test_unknown_key_rejected(table: str):
    data = _data()
    data[table]["surprise"] = 1.0
    with pytest.raises(ConfigError, match=rf"\[{table}\].*unknown key 'surprise'"):
        fossen_matrix_vehicle_from_dict(data, "x.toml")


@pytest.mark.parametrize(
    "table,key",
    [
        ("hull", "length_m"),
        ("propeller", "KT_0"),
        ("damping", "time_constant_yaw_s"),
        ("environment", "rho_cross_flow_kg_m3"),
        ("actuators", "max_rpm"),
        ("fins", "source"),
        ("vehicle", "family"),
    ],
)
def test_missing_key_rejected(table: str, key: str):
    data = _data()
    del data[table][key]
    with pytest.raises(ConfigError, match=rf"x.toml \[{table}\]: missing key '{key}'"):
        fossen_matrix_vehicle_from_dict(data, "x.toml")


def test_missing_table_and_unknown_table_rejected():
    data = _data()
    del data["added_mass"]
    with pytest.raises(ConfigError, match="missing key 'added_mass'"):
        fossen_matrix_vehicle_from_dict(data, "x.toml")
    data = _data()
    data["extra"] = {}
    with pytest.raises(ConfigError, match="unknown key 'extra'"):
        fossen_matrix_vehicle_from_dict(data, "x.toml")


@pytest.mark.parametrize(
    "table,key,value,match",
    [
        ("vehicle", "family", "healey-lienard", "not one of"),
        ("hull", "length_m", -1.6, "must be > 0"),
        ("hull", "length_m", 0.1, "must exceed diameter_m"),
        ("hull", "r_g_m", [0.0, 0.0, -0.01], "CG must lie below the CB"),
        ("hull", "r_g_m", [0.0, 0.02], "list of 3 numbers"),
        ("propeller", "KT_0", "0.45", "must be a number"),
        ("actuators", "max_fin_deg", 120.0, "above the maximum"),
        ("hull", "cross_flow_strips", 20.5, "must be an integer"),
    ],
)
def test_bad_values_rejected(table: str, key: str, value: object, match: str):
    data = _data()
    data[table][key] = value
    with pytest.raises(ConfigError, match=match):
        fossen_matrix_vehicle_from_dict(data, "x.toml")


def test_unknown_name_and_bad_file(tmp_path: Path):
    with pytest.raises(ConfigError, match="unknown vehicle 'remus600'"):
        load_fossen_matrix_vehicle("remus600")
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="invalid TOML"):
        load_fossen_matrix_vehicle(bad)
    with pytest.raises(ConfigError, match="file not found"):
        load_fossen_matrix_vehicle(tmp_path / "none.toml")

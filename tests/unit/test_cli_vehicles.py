"""``auvtrack vehicles`` and ``auvtrack design-model`` through ``presentation.cli.main`` in this process (the
``auvtrack_cli`` fixture: the console script's code, exit code and output; the installed script runs as a
subprocess in tests/unit/test_console_script.py), and vehicles as files."""

from __future__ import annotations

import json

import pytest

from auvtrack.errors import ConfigError
from auvtrack.vehicles import (
    FossenMatrixVehicle,
    Vehicle,
    load_any_vehicle,
    load_fossen_matrix_vehicle,
    load_vehicle,
    shipped_vehicles,
)


@pytest.fixture
def _auvtrack(auvtrack_cli):
    return lambda *args, cwd=None: auvtrack_cli(args, cwd=cwd)


def _same_vehicle(a, b, names=True):
    import dataclasses

    import numpy as np

    assert dict(a.hydro) == dict(b.hydro)
    for f in dataclasses.fields(a.rigid_body):
        np.testing.assert_array_equal(getattr(a.rigid_body, f.name), getattr(b.rigid_body, f.name))
    assert a.actuators == b.actuators and a.propulsion == b.propulsion and a.crossflow == b.crossflow
    if names:
        assert a.name == b.name and a.family == b.family


def test_vehicles_lists_shipped_vehicles_with_their_limits(_auvtrack):
    proc = _auvtrack("vehicles", "--json")
    assert proc.returncode == 0, proc.stderr
    rows = {r["name"]: r for r in json.loads(proc.stdout)}
    assert set(rows) == set(shipped_vehicles()) >= {"nps-auv-ii-paper", "nps-auv-ii-mss", "remus100-mss"}
    # the limits of the data files: MSS npsauv.m 1500 rpm, remus100.m 1525 rpm and 20 deg, the paper 30 deg
    assert rows["nps-auv-ii-mss"]["shaft_limit_rpm"] == 1500.0
    assert rows["remus100-mss"]["shaft_limit_rpm"] == 1525.0
    assert rows["remus100-mss"]["fin_limit_deg"] == pytest.approx(20.0, rel=1e-15)
    assert rows["nps-auv-ii-paper"]["fin_limit_deg"] == pytest.approx(30.0, rel=1e-15)
    assert {r["family"] for r in rows.values()} == {"paper6", "npsauv", "fossen-matrix"}
    table = _auvtrack("vehicles")
    assert table.returncode == 0 and "remus100-mss" in table.stdout and "1525" in table.stdout


def test_every_shipped_file_names_its_family_and_a_source_per_table():
    import tomllib
    from importlib import resources

    from auvtrack.vehicles.registry import SHIPPED_VEHICLES

    for name, file in SHIPPED_VEHICLES.items():
        data = tomllib.loads(resources.files("auvtrack.vehicles.data").joinpath(file).read_text())
        assert data["vehicle"]["family"] in ("paper6", "npsauv", "fossen-matrix"), name
        for table, body in data.items():
            assert isinstance(body.get("source"), str) and body["source"], (name, table)


def test_load_any_vehicle_returns_the_familys_object():
    assert isinstance(load_any_vehicle("remus100-mss"), FossenMatrixVehicle)
    assert load_any_vehicle("remus100-mss") == load_fossen_matrix_vehicle("remus100-mss")
    nps = load_any_vehicle("nps-auv-ii-mss")
    assert isinstance(nps, Vehicle) and nps.family == "npsauv"
    _same_vehicle(nps, load_vehicle("nps-auv-ii-mss"))
    assert load_any_vehicle("remus100-design").family == "paper6"


def test_user_vehicle_toml_by_path_round_trip(tmp_path, _auvtrack):
    """A user's own vehicle: a copy of a shipped file under another name loads to the same object."""
    from importlib import resources

    text = resources.files("auvtrack.vehicles.data").joinpath("nps_auv_ii_paper.toml").read_text()
    path = tmp_path / "my-auv.toml"
    path.write_text(
        text.replace('name = "nps-auv-ii-paper"', 'name = "my-auv"').replace("Ndr = -1.3e-2", "Ndr = -1.5e-2")
    )
    mine = load_any_vehicle(path)
    assert mine.name == "my-auv" and mine.hydro["Ndr"] == -1.5e-2 and mine.family == "paper6"
    _same_vehicle(mine.with_hydro(Ndr=-1.3e-2), load_vehicle("nps-auv-ii-paper"), names=False)
    proc = _auvtrack("vehicles", str(path), "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)[-1]["name"] == "my-auv"


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda t: t.replace('family = "paper6"', 'family = "sub"'), "family"),
        (lambda t: t.replace('family = "paper6"', 'family = "fossen-matrix"'), "unknown key|missing"),
        (lambda t: t.replace('family = "paper6"', 'family = "npsauv"'), "propulsion"),
    ],
)
def test_wrong_family_is_a_config_error(tmp_path, edit, needle, _auvtrack):
    from importlib import resources

    text = resources.files("auvtrack.vehicles.data").joinpath("nps_auv_ii_paper.toml").read_text()
    path = tmp_path / "bad.toml"
    path.write_text(edit(text))
    with pytest.raises(ConfigError, match=needle):
        load_any_vehicle(path)
    proc = _auvtrack("vehicles", str(path))
    assert proc.returncode == 2 and proc.stderr.startswith("auvtrack: error: ") and proc.stderr.count("\n") == 1


def test_unknown_vehicle_lists_the_shipped_ones():
    with pytest.raises(ConfigError, match="shipped: nps-auv-ii-design, nps-auv-ii-mss, nps-auv-ii-paper"):
        load_any_vehicle("remus-600")


def test_design_model_command_writes_a_loadable_vehicle(tmp_path, _auvtrack):
    out = tmp_path / "remus100-design.toml"
    proc = _auvtrack("design-model", "--vehicle", "remus100-mss", "--out", str(out), "--samples", "400", "--json")
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["plant"] == "remus100-mss" and report["n_fit"] + report["n_holdout"] == 400
    assert set(report["equations"]) == {"6a", "6b", "6c", "6d", "6e", "6f"}
    v = load_any_vehicle(out)
    assert v.family == "paper6" and v.hydro["Mds"] == report["coefficients"]["Mds"]
    again = _auvtrack("design-model", "--vehicle", "remus100-mss", "--out", str(out), "--samples", "400")
    assert again.returncode == 2 and "exists" in again.stderr
    text = _auvtrack("design-model", "--vehicle", "nps-auv-ii-paper", "--samples", "200")
    assert text.returncode == 0 and "(6f)" in text.stdout

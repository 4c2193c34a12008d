"""``--vehicle NAME|PATH`` on plan, simulate, reproduce and analyze, run through ``presentation.cli.main`` in
this process (the ``auvtrack_cli`` fixture: the code the console script runs, with its exit code and output; the
installed script itself runs as a subprocess in tests/unit/test_console_script.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest


@pytest.fixture
def _auvtrack(auvtrack_cli):
    return lambda *args, cwd=None: auvtrack_cli(args, cwd=cwd)


def test_plan_with_a_full_plant_vehicle_plans_on_its_design_model(tmp_path, _auvtrack):
    out = tmp_path / "ref.csv"
    proc = _auvtrack(
        "plan", "--builtin", "paper-helix", "--vehicle", "remus100-mss", "--duration", "10", "--out", str(out), "--json"
    )
    assert proc.returncode == 0, proc.stderr
    payload = json.loads(proc.stdout)
    assert payload["vehicle"] == "remus100-mss-design"
    # the REMUS design model's 20 deg fins bound the plan (the scenario asks 30 deg)
    assert payload["report"]["fin_limit_rad"] == pytest.approx(0.3490658503988659, rel=1e-12)
    shipped = _auvtrack(
        "plan",
        "--builtin",
        "paper-helix",
        "--vehicle",
        "remus100-design",
        "--duration",
        "10",
        "--out",
        str(tmp_path / "ref2.csv"),
    )
    assert shipped.returncode == 0, shipped.stderr
    # the on-the-fly fit and the shipped file are the same numbers: the same plan (to the round-off of the fit's
    # least squares, which differs in the last bits between BLAS builds and CPUs: 5e-16 relative seen)
    fly, ship = out.read_text().splitlines(), (tmp_path / "ref2.csv").read_text().splitlines()
    assert fly[0] == ship[0] and len(fly) == len(ship)
    a = np.loadtxt(fly[1:], delimiter=",")
    b = np.loadtxt(ship[1:], delimiter=",")
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def test_simulate_and_reproduce_take_a_vehicle(tmp_path, _auvtrack):
    proc = _auvtrack(
        "simulate",
        "--builtin",
        "paper-helix",
        "--vehicle",
        "nps-auv-ii-design",
        "--duration",
        "10",
        "--out",
        str(tmp_path / "sim"),
        "--no-figures",
        "--no-report",
        "--json",
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["vehicle"] == "nps-auv-ii-design" and summary["controller_vehicle"] == "nps-auv-ii-design"
    assert json.loads((tmp_path / "sim" / "corrected" / "summary.json").read_text())["status"] == "ok"
    rep = _auvtrack(
        "reproduce",
        "--controller",
        "corrected",
        "--vehicle",
        "nps-auv-ii-design",
        "--duration",
        "5",
        "--out",
        str(tmp_path / "rep"),
        "--no-figures",
        "--no-report",
        "--json",
    )
    assert rep.returncode == 0, rep.stderr
    assert json.loads(rep.stdout)[0]["vehicle"] == "nps-auv-ii-design"


def test_analyze_takes_a_vehicle(_auvtrack):
    proc = _auvtrack("analyze", "--controller", "corrected", "--vehicle", "nps-auv-ii-paper", "--json")
    base = _auvtrack("analyze", "--controller", "corrected", "--json")
    assert proc.returncode == 0 and base.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == json.loads(base.stdout)  # the default vehicle, named
    remus = _auvtrack("analyze", "--controller", "corrected", "--vehicle", "remus100-design", "--json")
    assert remus.returncode == 0, remus.stderr
    assert json.loads(remus.stdout)[0]["max_real"] != json.loads(base.stdout)[0]["max_real"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        # simulate and reproduce fly the REMUS full plant (test_cli_simulate_remus, test_cli_reproduce_plant_vehicle)
        (("reproduce", "--vehicle", "remus100-mss", "--plant", "full", "--controller", "printed"), "not available"),
        (("simulate", "--builtin", "paper-helix", "--vehicle", "remus100-design", "--plant", "full"), "no full plant"),
        (("plan", "--builtin", "paper-helix", "--vehicle", "nautilus"), "shipped: "),
        (("reproduce", "--vehicle", "nowhere/auv.toml"), "does not exist"),
    ],
)
def test_vehicle_option_errors_are_one_line_exit_2(tmp_path, args, needle, _auvtrack):
    proc = _auvtrack(*args, "--out", str(tmp_path / "out"))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("auvtrack: error: ") and proc.stderr.count("\n") == 1, proc.stderr
    assert needle in proc.stderr
    assert not (tmp_path / "out").exists()

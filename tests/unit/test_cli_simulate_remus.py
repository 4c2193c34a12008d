"""``auvtrack simulate`` on the REMUS 100 (issues #12, #13 contracts): a scenario naming
``vehicle = "remus100-mss"`` flies it on its design model (``--plant design``) or its own full plant
(``--plant full``); the summary has the keys of the NPS AUV II's, ``constrained`` adds the largest
commands sent to the plant; those stay inside the REMUS 100's 20 deg / 1525 rpm."""

import json
import math

import pandas as pd
import pytest

from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS

DURATION = "5"
FIN_LIMIT_DEG = 20.0  # remus100-mss [fins]
SHAFT_LIMIT_RPM = 1525.0  # remus100-mss [propeller]


@pytest.fixture
def nps_keys(tmp_path, repo_root, auvtrack_cli):
    """The summary keys ``auvtrack simulate`` writes for the NPS AUV II today (examples/line.toml)."""
    out = tmp_path / "nps"
    args = [
        str(repo_root / "examples" / "line.toml"),
        "--out",
        str(out),
        "--duration",
        "2",
        "--dt",
        "0.01",
        "--no-figures",
    ]
    r = auvtrack_cli(["simulate", *args, "--no-report", "--initial-error", "section-iv"])
    assert r.returncode == 0, r.stderr
    return set(json.loads((out / "corrected" / "summary.json").read_text()))


def _simulate(auvtrack_cli, repo_root, out, *args):
    helix = str(repo_root / "examples" / "remus-helix.toml")
    r = auvtrack_cli(
        ["simulate", helix, "--initial-error", "section-iv", "--duration", DURATION, "--no-figures", "--no-report"]
        + ["--out", str(out), *args]
    )
    return r


@pytest.mark.parametrize(
    ("controller", "plant", "extra"),
    [
        ("corrected", "design", set()),
        ("corrected", "full", set()),
        ("constrained", "full", {"max_abs_shaft_cmd_rpm", "max_abs_fin_cmd_deg"}),
    ],
)
def test_remus_runs_write_the_nps_summary_keys(tmp_path, repo_root, auvtrack_cli, nps_keys, controller, plant, extra):
    out = tmp_path / "run"
    r = _simulate(auvtrack_cli, repo_root, out, "--controller", controller, "--plant", plant)
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / controller / "summary.json").read_text())
    assert set(summary) == nps_keys | extra
    assert summary["status"] == "ok" and summary["t_end_s"] == pytest.approx(5.0)
    assert summary["plant"] == plant and summary["controller_vehicle"] == "remus100-design"
    assert summary["vehicle"] == ("remus100-mss" if plant == "full" else "remus100-design")
    # the vehicle-scaled Sec. IV error: positions x 1.6 m / 5.3 m (REMUS length over the NPS AUV II's)
    assert summary["initial_error"]["x"] == pytest.approx(0.3 * 1.6 / 5.3, rel=1e-3)
    ts = pd.read_parquet(out / controller / "timeseries.parquet")
    assert tuple(ts.columns) == TIMESERIES_COLUMNS and len(ts) == 501
    fins = max(ts["delta_r"].abs().max(), ts["delta_s"].abs().max())
    assert math.degrees(fins) <= FIN_LIMIT_DEG + 1e-9
    if plant == "full":
        assert (ts["delta_b"] == 0.0).all()  # the REMUS 100 has no bow planes
    # the initial position error has not grown past twice its size in 5 s
    assert summary["max_position_error_m"] < 2 * math.dist((0, 0, 0), [summary["initial_error"][k] for k in "xyz"])
    if extra:
        assert 0.0 < summary["max_abs_fin_cmd_deg"] <= FIN_LIMIT_DEG + 1e-9
        assert 0.0 < summary["max_abs_shaft_cmd_rpm"] <= SHAFT_LIMIT_RPM
        assert summary["max_abs_fin_cmd_deg"] == pytest.approx(math.degrees(fins), rel=1e-9)


GM_DESIGN = ("--current-model", "gauss-markov", "--current-time-constant", "5")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--controller", "constrained", "--plant", "design"), "run it on plant 'full'"),
        (("--controller", "constrained"), "run it on plant 'full'"),  # --plant paper: the design model
        (("--plant", "design", *GM_DESIGN), "constant current only"),
    ],
)
def test_remus_bad_combinations_are_one_line_exit_2(tmp_path, repo_root, auvtrack_cli, args, needle):
    out = tmp_path / "out"
    r = _simulate(auvtrack_cli, repo_root, out, *args)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("auvtrack: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert needle in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_constrained_stays_refused_on_an_nps_scenario(tmp_path, repo_root, auvtrack_cli):
    out = tmp_path / "out"
    r = auvtrack_cli(
        ["simulate", str(repo_root / "examples" / "line.toml"), "--controller", "constrained", "--out", str(out)]
    )
    assert r.returncode == 2 and "fossen-matrix vehicle" in r.stderr and r.stderr.count("\n") == 1
    assert not out.exists()


def test_vehicle_option_flies_the_fitted_design_model_as_the_shipped_one(tmp_path, repo_root, auvtrack_cli):
    # the contract's form (--vehicle remus100-mss: the design model fitted to the plant) against the scenario's
    # own [scenario] vehicle with its [plan] remus100-design (the shipped file of the same fit): the same run
    runs = {}
    for name, args in (("option", ("--vehicle", "remus100-mss")), ("scenario", ())):
        out = tmp_path / name
        r = _simulate(auvtrack_cli, repo_root, out, "--controller", "corrected", "--plant", "full", *args)
        assert r.returncode == 0, r.stderr
        runs[name] = json.loads((out / "corrected" / "summary.json").read_text())
    assert runs["option"]["controller_vehicle"] == "remus100-mss-design"
    assert runs["scenario"]["controller_vehicle"] == "remus100-design"
    for key in ("final_position_error_m", "max_position_error_m", "final_euler_error_deg"):
        assert runs["option"][key] == pytest.approx(runs["scenario"][key], rel=1e-6)


def test_design_plant_run_equals_the_paper_plant_run_of_the_design_model():
    # two code paths, one experiment: run_remus on plant "design" (analysis.remus_section_iv) and run_section_iv
    # on the paper plant with the fitted design vehicle (the NPS path), same error, gains, fins: the same run
    import numpy as np

    from auvtrack.analysis.reproduction import SECTION_IV_INITIAL_ERROR
    from auvtrack.presentation.commands.simulate import _run, fly_plant_vehicle, scenario_with_vehicle, vehicle_flight

    sc = scenario_with_vehicle(None, "paper-helix", "remus100-mss", "paper")
    e0 = SECTION_IV_INITIAL_ERROR
    ts_n, s_n = _run(sc, "corrected", "paper", 10.0, sc.dt_s, e0, 10.0, "plus", None)
    pv = vehicle_flight(sc, "remus100-mss")[0]
    ts_r, s_r = fly_plant_vehicle(sc, pv, "corrected", "design", 10.0, sc.dt_s, e0, 10.0, "plus", None, False)
    assert set(ts_r) == set(ts_n) and set(s_r) == set(s_n)
    for c in ts_n:
        np.testing.assert_allclose(ts_r[c], ts_n[c], rtol=1e-12, atol=1e-12, err_msg=c)
    differ = {k for k in s_n if s_n[k] != s_r[k]}
    assert differ == {"plant", "wall_time_s"}, differ

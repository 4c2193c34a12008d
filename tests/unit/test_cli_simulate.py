"""``auvtrack simulate``: good input writes the run in the reproduce format; bad input -> exit 2, one
line, no files; a failed run -> exit 1."""

import json

import pandas as pd
import pytest

from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS


@pytest.fixture
def run(auvtrack_cli):
    """``auvtrack simulate ARGS`` in this process (tests/conftest.py)."""
    return lambda *args, cwd=None: auvtrack_cli(["simulate", *args], cwd=cwd)


def test_corrected_variant_tracks_the_example_line(tmp_path, repo_root, run):
    out = tmp_path / "run"
    r = run(
        str(repo_root / "examples" / "line.toml"),
        "--out",
        str(out),
        "--duration",
        "20",
        "--no-figures",
        "--json",
        "--initial-error",
        "section-iv",
        "--dt",
        "0.01",
    )
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["status"] == "ok" and summary["variant"] == "corrected"
    ts = pd.read_parquet(out / "corrected" / "timeseries.parquet")  # Parquet by default
    assert tuple(ts.columns) == TIMESERIES_COLUMNS and len(ts) == 2001
    # the Sec. IV initial position error (0.3, 0.3, 0.2) m has decayed below 5 mm after 20 s
    assert summary["final_position_error_m"] < 5e-3 < summary["max_position_error_m"]
    assert (out / "report.html").exists()


def test_failed_run_exits_1(tmp_path, run):
    # the printed law no longer stops on this scenario (it is as printed, Euler errors unwrapped: it runs the
    # 200 s far off the path); the full plant stops in the propeller model's domain (docs/controller.md §6)
    r = run(
        "--builtin",
        "paper-helix",
        "--out",
        str(tmp_path / "p"),
        "--plant",
        "full",
        "--no-figures",
        "--no-report",
        "--initial-error",
        "section-iv",
    )
    assert r.returncode == 1
    assert "nonfinite" in r.stdout and r.stderr.count("\n") == 1


@pytest.mark.parametrize(
    "args,pattern",
    [
        (["nope.toml"], "file not found"),
        ([], "give a scenario file or --builtin"),
        (["--builtin", "paper-helix", "--dt", "0"], "--dt must be"),
        (["--builtin", "no-such"], "no-such"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, pattern, run):
    out = tmp_path / "out"
    r = run(*args, "--out", str(out))
    assert r.returncode == 2
    assert r.stderr.startswith("auvtrack: error:") and r.stderr.count("\n") == 1
    assert pattern in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_unknown_key_in_scenario_is_named(tmp_path, repo_root, run):
    bad = tmp_path / "bad.toml"
    bad.write_text((repo_root / "examples" / "line.toml").read_text().replace("[curve]", "[curve]\ndirection_deg = 3"))
    r = run(str(bad), "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "direction_deg" in r.stderr and not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "limit,pattern",
    [
        ("fin_limit_deg = 5.0", "exceeds the fin limit 5 deg"),
        ("thrust_limit_N = 10.0", "exceeds the limit 10 N"),
        ("min_surge_m_s = 1.5", "surge"),
        ("pitch_margin_deg = 88.0", "90 deg"),
    ],
)
def test_simulate_plans_with_every_limit_of_the_scenario(tmp_path, repo_root, limit, pattern, run, auvtrack_cli):
    """A scenario that `plan` rejects is rejected by `simulate` too, with the same message, exit 2."""
    sc = tmp_path / "limited.toml"
    sc.write_text((repo_root / "examples" / "spline.toml").read_text().replace("dt_s = 0.05", f"dt_s = 0.05\n{limit}"))
    # a 20 s horizon (of the scenario's 60 s) holds a violation of every limit and halves the planning
    p = auvtrack_cli(["plan", str(sc), "--out", str(tmp_path / "ref.csv"), "--duration", "20"])
    assert p.returncode == 2 and pattern in p.stderr, p.stderr
    r = run(str(sc), "--out", str(tmp_path / "out"), "--no-figures", "--no-report", "--duration", "20")
    assert r.returncode == 2, r.stdout
    assert r.stderr == p.stderr  # the same check, the same words
    assert not (tmp_path / "out").exists()

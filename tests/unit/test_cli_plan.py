"""``auvtrack plan``: CSV output, summary, JSON, overrides and one-line errors (exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from auvtrack.planning import builtin_scenario
from auvtrack.presentation.cli import main
from auvtrack.presentation.commands.plan import CSV_COLUMNS

REPO = Path(__file__).resolve().parents[2]


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_builtin_paper_helix_csv(tmp_path, capsys):
    out = tmp_path / "ref.csv"
    code, stdout, err = run(
        ["plan", "--builtin", "paper-helix", "--out", str(out), "--duration", "10", "--dt", "0.5"], capsys
    )
    assert code == 0, err
    df = pd.read_csv(out)
    assert (
        tuple(df.columns)
        == CSV_COLUMNS
        == (
            "t",
            "x",
            "y",
            "z",
            "phi",
            "theta",
            "psi",
            "u",
            "v",
            "w",
            "p",
            "q",
            "r",
            "T",
            "delta_r",
            "delta_s",
            "delta_b",
        )
    )
    from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS

    assert all(c in TIMESERIES_COLUMNS for c in CSV_COLUMNS)  # one vocabulary ...
    assert [c for c in TIMESERIES_COLUMNS if c in CSV_COLUMNS] == list(CSV_COLUMNS)  # ... and one order
    assert len(df) == 21 and df["t"].iloc[-1] == 10.0
    ref = builtin_scenario("paper-helix").plan(duration=10.0, dt=0.5)
    for col in CSV_COLUMNS[1:]:
        np.testing.assert_array_equal(df[col].to_numpy(), ref.signal(col))  # lossless (17 digits)
    assert "(6d)" in stdout and "rudder" in stdout and "mode paper" in stdout
    assert f"wrote {out}" in stdout


def test_json_and_mode_override(tmp_path, capsys):
    out = tmp_path / "ref.csv"
    code, stdout, _ = run(
        [
            "plan",
            "--builtin",
            "paper-helix",
            "--out",
            str(out),
            "--mode",
            "consistent",
            "--duration",
            "4",
            "--dt",
            "0.5",
            "--json",
        ],
        capsys,
    )
    assert code == 0
    payload = json.loads(stdout)
    rep = payload["report"]
    assert payload["scenario"] == "paper-helix" and rep["mode"] == "consistent"
    assert max(rep["residuals"].values()) < 1e-8
    assert rep["fin_limit_rad"] == pytest.approx(np.radians(30))


def test_scenario_file(tmp_path, capsys):
    out = tmp_path / "sub" / "line.csv"
    code, _, err = run(["plan", str(REPO / "examples" / "line.toml"), "--out", str(out), "--duration", "5"], capsys)
    assert code == 0, err
    df = pd.read_csv(out)
    assert np.allclose(df[["p", "q", "r"]].to_numpy(), 0.0, atol=1e-14)


@pytest.mark.parametrize(
    "args, match",
    [
        (["--builtin", "nope"], "unknown built-in scenario 'nope'"),
        ([], "give either SCENARIO_FILE or --builtin NAME"),
        (["--dt", "0.3", "--builtin", "paper-helix", "--duration", "1"], "multiple"),
        (["--builtin", "paper-helix", "--mode", "exact"], "exact"),
    ],
)
def test_bad_input_one_line_exit_2(tmp_path, capsys, args, match):
    out = tmp_path / "x.csv"
    code, _, err = run(["plan", *args, "--out", str(out)], capsys)
    assert code == 2
    assert err.startswith("auvtrack: error: ") and err.count("\n") == 1
    assert match in err
    assert not out.exists()


def test_unknown_key_and_infeasible_scenario(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[scenario]\nname = "x"\n[curve]\nkind = "helix"\nradius_m = 5.0\nangular_rate_rad_s = 0.4\n'
        "radius = 3\n[plan]\nduration_s = 5.0\ndt_s = 0.1\n"
    )
    out = tmp_path / "x.csv"
    code, _, err = run(["plan", str(bad), "--out", str(out)], capsys)
    assert code == 2 and "unknown key 'radius'" in err and "allowed:" in err
    bad.write_text(
        '[scenario]\nname = "x"\n[curve]\nkind = "helix"\nradius_m = 5.0\nangular_rate_rad_s = 0.4\n'
        "[plan]\nduration_s = 5.0\ndt_s = 0.1\n"
    )
    code, _, err = run(["plan", str(bad), "--out", str(out)], capsys)
    assert code == 2 and "exceeds the fin limit" in err and err.count("\n") == 1
    assert not out.exists()

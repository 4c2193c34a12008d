"""A run's time series: Parquet by default, CSV on request, both read back to the written values; one
column vocabulary and one state order for the plan CSV, the time series files and ``to_dataframe()``."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS
from auvtrack.errors import ConfigError
from auvtrack.presentation.cli import cli
from auvtrack.presentation.timeseries import (
    FILENAMES,
    find_timeseries,
    read_timeseries,
    write_timeseries,
)


def _synthetic(n=257, seed=0):
    """Values a text format gets wrong when it prints too few digits: random mantissas, tiny, huge, -0.0."""
    rng = np.random.default_rng(seed)
    ts = {c: rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n) for c in TIMESERIES_COLUMNS}
    ts["t"] = np.cumsum(rng.uniform(1e-3, 1e-2, n))
    ts["x"][:3] = (0.1, -0.0, 5e-324)  # 0.1 is not exact in binary; the smallest subnormal
    ts["V3"][5] = np.nan  # a run that stopped: non-finite V3 stays NaN
    return ts


def _bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def test_parquet_reads_back_to_the_bit(tmp_path):
    ts = _synthetic()
    path = write_timeseries(tmp_path, ts)  # default format
    assert path.name == "timeseries.parquet"
    assert tuple(pd.read_parquet(path).columns) == TIMESERIES_COLUMNS
    back = read_timeseries(path)
    assert tuple(back) == TIMESERIES_COLUMNS
    for c in TIMESERIES_COLUMNS:
        np.testing.assert_array_equal(_bits(back[c]), _bits(ts[c]), err_msg=c)


def test_csv_reads_back_to_the_printed_precision(tmp_path):
    ts = _synthetic(seed=1)
    path = write_timeseries(tmp_path, ts, "csv")
    assert path.name == "timeseries.csv"
    assert path.read_text().splitlines()[0] == ",".join(TIMESERIES_COLUMNS)
    back = read_timeseries(tmp_path)  # a directory is found by its file
    for c in TIMESERIES_COLUMNS:
        printed = np.array([float(f"{v:.17g}") for v in ts[c]])  # what 17 significant digits keep
        np.testing.assert_array_equal(back[c], printed, err_msg=c)
        # 17 digits identify a float64, so the value itself comes back (NaN stays NaN)
        np.testing.assert_array_equal(back[c], ts[c], err_msg=c)


def test_writing_one_format_removes_the_other_and_two_files_are_refused(tmp_path):
    ts = _synthetic(n=10)
    write_timeseries(tmp_path, ts, "csv")
    write_timeseries(tmp_path, ts, "parquet")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["timeseries.parquet"]
    (tmp_path / "timeseries.csv").write_text("t\n")
    with pytest.raises(ConfigError, match="both timeseries.parquet and timeseries.csv"):
        find_timeseries(tmp_path)


def test_unreadable_parquet_is_a_config_error(tmp_path):
    path = write_timeseries(tmp_path, _synthetic(n=50))
    path.write_bytes(path.read_bytes()[:200])  # truncated
    with pytest.raises(ConfigError, match="not a readable Parquet file"):
        read_timeseries(path)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One short closed-loop run written by `simulate` in each format (in-process: the CLI code is the same)."""
    base = tmp_path_factory.mktemp("formats")
    out = {}
    for fmt in ("parquet", "csv"):
        d = base / fmt
        args = [
            "simulate",
            "--builtin",
            "paper-helix",
            "--duration",
            "4",
            "--dt",
            "0.02",
            "--no-figures",
            "--initial-error",
            "section-iv",
            "-q",
            "--out",
            str(d),
        ]
        r = CliRunner().invoke(cli, args + ([] if fmt == "parquet" else ["--format", "csv"]))
        assert r.exit_code == 0, r.output
        out[fmt] = d
    return out


def test_simulate_writes_parquet_by_default_and_csv_on_request(runs):
    assert find_timeseries(runs["parquet"] / "corrected").name == FILENAMES["parquet"]
    assert find_timeseries(runs["csv"] / "corrected").name == FILENAMES["csv"]
    assert not (runs["parquet"] / "corrected" / "timeseries.csv").exists()
    assert not (runs["csv"] / "corrected" / "timeseries.parquet").exists()
    a, b = read_timeseries(runs["parquet"] / "corrected"), read_timeseries(runs["csv"] / "corrected")
    assert len(a["t"]) == 201
    for c in TIMESERIES_COLUMNS:  # the same run, two formats, the same float64 values
        np.testing.assert_array_equal(a[c], b[c], err_msg=c)
    sizes = {f: (runs[f] / "corrected" / FILENAMES[f]).stat().st_size for f in runs}
    assert sizes["parquet"] < sizes["csv"] / 2, sizes


@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_report_reads_both_formats(runs, fmt, tmp_path):
    from auvtrack.presentation.report import load_run

    (variant,) = load_run(runs[fmt])
    assert variant.name == "corrected" and len(variant.t) == 201
    html = tmp_path / f"{fmt}.html"
    r = CliRunner().invoke(cli, ["report", str(runs[fmt]), "-o", str(html)])
    assert r.exit_code == 0, r.output
    assert html.stat().st_size > 100_000 and "corrected" in html.read_text(encoding="utf-8")


def test_reproduce_and_rerun_take_format(tmp_path):
    r = CliRunner().invoke(
        cli,
        [
            "reproduce",
            "--out",
            str(tmp_path / "r"),
            "--controller",
            "corrected",
            "--duration",
            "1",
            "--dt",
            "0.05",
            "--no-figures",
            "--no-report",
            "-q",
            "--format",
            "csv",
        ],
    )
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "r" / "corrected").iterdir()) == ["summary.json", "timeseries.csv"]
    for name in ("reproduce", "simulate"):
        assert "--format [parquet|csv]" in CliRunner().invoke(cli, [name, "--help"]).output
    assert "--format [parquet|csv]" in CliRunner().invoke(cli, ["campaign", "rerun", "--help"]).output


def test_one_column_vocabulary_and_state_order(tmp_path):
    """to_dataframe() columns == plan CSV columns == time series columns (the state part), in order."""
    import auvtrack
    from auvtrack.control import BacksteppingController
    from auvtrack.presentation.commands.plan import CSV_COLUMNS

    ref = auvtrack.planning.builtin_scenario("paper-helix").plan(duration=1.0, dt=0.05)
    res = auvtrack.simulate(ref.state[0], duration=1.0, dt=0.05, controller=BacksteppingController(), reference=ref)
    frame = res.to_dataframe()
    states = list(TIMESERIES_COLUMNS[:13])  # t + the 12 states
    assert list(frame.columns[:13]) == states == list(CSV_COLUMNS[:13])
    assert [c for c in frame.columns if c in TIMESERIES_COLUMNS] == list(TIMESERIES_COLUMNS)
    r = CliRunner().invoke(
        cli,
        ["plan", "--builtin", "paper-helix", "--duration", "1", "--dt", "0.05", "--out", str(tmp_path / "plan.csv")],
    )
    assert r.exit_code == 0, r.output
    plan = pd.read_csv(tmp_path / "plan.csv")
    assert list(plan.columns) == list(CSV_COLUMNS)
    # same names, same values: the plan's states are the reference the run tracked
    for c in states[1:]:
        np.testing.assert_array_equal(frame[f"{c}_ref"].to_numpy(), plan[c].to_numpy(), err_msg=c)
    np.testing.assert_array_equal(frame["t"].to_numpy(), plan["t"].to_numpy())

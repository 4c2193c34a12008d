"""``auvtrack reproduce``: file layout, formats, exit codes."""

import json

import numpy as np
import pandas as pd
import pytest

from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS
from auvtrack.presentation.cli import main


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    return exc.value.code, capsys.readouterr()


def test_reproduce_short_run_writes_files(tmp_path, capsys):
    code, out = run(["reproduce", "--out", str(tmp_path), "--duration", "20", "--dt", "0.02"], capsys)
    assert code == 0, out.err
    for v in ("printed", "corrected"):
        d = tmp_path / v
        df = pd.read_parquet(d / "timeseries.parquet")  # Parquet by default
        assert tuple(df.columns) == TIMESERIES_COLUMNS and not (d / "timeseries.csv").exists()
        assert df["t"].iloc[0] == 0.0
        np.testing.assert_allclose(df["delta_b"], -df["delta_s"])
        s = json.loads((d / "summary.json").read_text())
        for key in (
            "variant",
            "plant",
            "status",
            "final_position_error_m",
            "final_euler_error_deg",
            "max_position_error_m",
            "rudder_saturated_fraction",
            "claims",
        ):
            assert key in s
        assert s["variant"] == v and s["plant"] == "paper"
        assert all(set(c) >= {"claim", "paper", "measured", "holds"} for c in s["claims"])
        for i in range(2, 8):
            assert (d / f"fig{i}.png").stat().st_size > 10_000
    md = (tmp_path / "claims.md").read_text()
    assert "printed" in md and "corrected" in md and "u_e converges" in md


def test_reproduce_bad_input_exits_2(tmp_path, capsys):
    code, out = run(["reproduce", "--out", str(tmp_path), "--error-signs", "+-"], capsys)
    assert code == 2
    assert out.err.startswith("auvtrack: error:") and len(out.err.strip().splitlines()) == 1
    code, out = run(["reproduce", "--out", str(tmp_path), "--controller", "tuned"], capsys)
    assert code == 2

"""``auvtrack reproduce --plant full --controller constrained``: files, summary keys, bad input."""

import json

import numpy as np
import pandas as pd
import pytest

from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS
from auvtrack.presentation.cli import main
from auvtrack.presentation.timeseries import find_timeseries


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    return exc.value.code, capsys.readouterr()


def test_constrained_reproduce_writes_the_contract_keys(tmp_path, capsys):
    code, out = run(
        [
            "reproduce",
            "--plant",
            "full",
            "--controller",
            "constrained",
            "--out",
            str(tmp_path),
            "--duration",
            "10",
            "--current-speed",
            "0.2",
            "--current-direction-deg",
            "45",
            "--no-figures",
            "--no-report",
            "-q",
        ],
        capsys,
    )
    assert code == 0, out.err
    d = tmp_path / "constrained"
    path = find_timeseries(d)
    assert path is not None and path.name == "timeseries.parquet"  # the default format
    df = pd.read_parquet(path)
    assert tuple(df.columns) == TIMESERIES_COLUMNS
    s = json.loads((d / "summary.json").read_text())
    assert s["variant"] == "constrained" and s["plant"] == "full" and s["status"] == "ok"
    assert s["current"] == {"speed_m_s": 0.2, "direction_deg": 45.0}
    # the largest commands sent to the plant are inside the actuator ranges, and the applied fins too
    assert 0.0 < s["max_abs_shaft_cmd_rpm"] <= 1500.0
    assert 0.0 < s["max_abs_fin_cmd_deg"] <= 20.0
    assert np.all(np.abs(np.degrees(df[["delta_r", "delta_s", "delta_b"]].to_numpy())) <= 20.0 + 1e-9)
    # the law's own demands exceeded the fin range early on: the limits were really exercised
    assert np.max(np.abs(np.degrees(df["delta_r_cmd"]))) > 20.0


@pytest.mark.parametrize(
    "argv",
    [
        ["--controller", "constrained"],  # paper plant
        ["--plant", "full", "--controller", "constrained", "--controller", "corrected"],
        ["--plant", "full", "--controller", "constrained", "--current-speed", "-1"],
        ["--plant", "full", "--current-speed", "0.2"],  # backstepping: not implemented
    ],
)
def test_constrained_reproduce_bad_input_exits_2(tmp_path, capsys, argv):
    code, out = run(["reproduce", "--out", str(tmp_path), *argv], capsys)
    assert code == 2
    assert out.err.startswith("auvtrack: error:") and len(out.err.strip().splitlines()) == 1

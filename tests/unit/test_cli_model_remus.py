"""Contract of issue #12: ``auvtrack model --vehicle remus100-mss --plant full`` reproduces MSS remus100.m.

Run through ``presentation.cli.main`` in this process (the ``auvtrack_cli`` fixture: the console script's code;
the installed script runs as a subprocess in tests/unit/test_console_script.py) against
tests/data/mss_remus100_reference.csv (a copy of /work/shared/data, MSS commit 736a3d1; tests/data/README.md):
every appended output to 1e-9 relative.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

REF = Path(__file__).resolve().parents[1] / "data" / "mss_remus100_reference.csv"
INPUTS = 18  # x_u .. x_psi, ui_delta_r, ui_delta_s, ui_n, Vc, betaVc, w_c


def _read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _write(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


@pytest.fixture
def _auvtrack(auvtrack_cli):
    return lambda *args, cwd=None: auvtrack_cli(args, cwd=cwd)


def test_model_remus_full_reproduces_mss_rows(tmp_path, _auvtrack):
    header, rows = _read(REF)
    src = _write(tmp_path / "in.csv", header[:INPUTS], [r[:INPUTS] for r in rows])
    out = tmp_path / "out.csv"
    proc = _auvtrack("model", "--vehicle", "remus100-mss", "--plant", "full", "--states", str(src), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    got_header, got_rows = _read(out)
    assert got_header == header  # inputs, then xdot_u .. xdot_psi and U: the reference's own columns
    assert [r[:INPUTS] for r in got_rows] == [r[:INPUTS] for r in rows]  # copied verbatim
    got = np.array([[float(v) for v in r[INPUTS:]] for r in got_rows])
    want = np.array([[float(v) for v in r[INPUTS:]] for r in rows])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)


def test_model_remus_current_columns_default_to_zero(tmp_path, _auvtrack):
    header, rows = _read(REF)
    no_current = [r[:15] for r in rows[:5]]
    src = _write(tmp_path / "in.csv", header[:15], no_current)
    zero = _write(tmp_path / "zero.csv", header[:INPUTS], [r + ["0", "0", "0"] for r in no_current])
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    for s, o in ((src, a), (zero, b)):
        proc = _auvtrack("model", "--vehicle", "remus100-mss", "--plant", "full", "--states", str(s), "--out", str(o))
        assert proc.returncode == 0, proc.stderr
    ra, rb = _read(a)[1], _read(b)[1]
    assert [r[15:] for r in ra] == [r[18:] for r in rb]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("--vehicle", "no-such-vehicle", "--plant", "full"), "shipped: nps-auv-ii-design"),
        (("--vehicle", "missing.toml", "--plant", "full"), "does not exist"),
        (("--vehicle", "remus100-mss", "--plant", "paper"), "design model"),
        (("--vehicle", "remus100-design", "--plant", "full"), "no full plant"),
    ],
)
def test_model_vehicle_errors_are_one_line_exit_2(tmp_path, args, needle, _auvtrack):
    header, rows = _read(REF)
    src = _write(tmp_path / "in.csv", header[:INPUTS], [r[:INPUTS] for r in rows[:2]])
    out = tmp_path / "out.csv"
    proc = _auvtrack("model", *args, "--states", str(src), "--out", str(out))
    assert proc.returncode == 2
    assert proc.stderr.startswith("auvtrack: error: ") and proc.stderr.count("\n") == 1, proc.stderr
    assert needle in proc.stderr
    assert not out.exists()


def test_model_reads_parquet_states(tmp_path, _auvtrack):
    import pyarrow as pa
    import pyarrow.parquet as pq

    header, rows = _read(REF)
    table = pa.table({h: [float(r[i]) for r in rows] for i, h in enumerate(header[:INPUTS])})
    src = tmp_path / "in.parquet"
    pq.write_table(table, src)
    out = tmp_path / "out.csv"
    proc = _auvtrack("model", "--vehicle", "remus100-mss", "--plant", "full", "--states", str(src), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    got = np.array([[float(v) for v in r[INPUTS:]] for r in _read(out)[1]])
    want = np.array([[float(v) for v in r[INPUTS:]] for r in rows])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    bad = tmp_path / "bad.parquet"
    bad.write_text("not parquet")
    proc = _auvtrack(
        "model", "--vehicle", "remus100-mss", "--plant", "full", "--states", str(bad), "--out", str(out) + "2"
    )
    assert proc.returncode == 2 and "not a readable Parquet file" in proc.stderr

"""Contract of issue #12: ``auvtrack model --vehicle remus100-mss --plant full`` reproduces MSS remus100.m.

Run as a subprocess (the console script) against tests/data/mss_remus100_reference.csv (a copy of
/work/shared/data, MSS commit 736a3d1; tests/data/README.md): every appended output to 1e-9 relative.
"""

from __future__ import annotations

import csv
import subprocess
import sys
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


def _auvtrack(*args):
    code = "import sys; from auvtrack.presentation.cli import main; sys.argv[0] = 'auvtrack'; main(sys.argv[1:])"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=600)


def test_model_remus_full_reproduces_mss_rows(tmp_path):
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


def test_model_remus_current_columns_default_to_zero(tmp_path):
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
def test_model_vehicle_errors_are_one_line_exit_2(tmp_path, args, needle):
    header, rows = _read(REF)
    src = _write(tmp_path / "in.csv", header[:INPUTS], [r[:INPUTS] for r in rows[:2]])
    out = tmp_path / "out.csv"
    proc = _auvtrack("model", *args, "--states", str(src), "--out", str(out))
    assert proc.returncode == 2
    assert proc.stderr.startswith("auvtrack: error: ") and proc.stderr.count("\n") == 1, proc.stderr
    assert needle in proc.stderr
    assert not out.exists()

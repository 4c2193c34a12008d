"""``auvtrack model``: full plant reproduces MSS npsauv.m through the CLI; user mistakes exit 2, one line, no file.

Reference: tests/data/mss_npsauv_reference.csv (MSS commit 736a3d1, see tests/data/README.md),
tolerance relative 1e-9 (absolute 1e-12 near zero).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from auvtrack.models.paper import paper_params, paper_rhs
from auvtrack.presentation.cli import main
from auvtrack.presentation.commands.model import FULL_IN_COLUMNS, PAPER_IN_COLUMNS, PAPER_OUT_COLUMNS
from auvtrack.vehicles import load_environment, load_vehicle

REF = Path(__file__).resolve().parents[1] / "data" / "mss_npsauv_reference.csv"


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


def _run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out, err = capsys.readouterr()
    return exc.value.code, out, err


@pytest.fixture
def states_csv(tmp_path):
    """The reference file's 22 input columns only."""
    header, rows = _read(REF)
    n = len(FULL_IN_COLUMNS)
    assert tuple(header[:n]) == FULL_IN_COLUMNS
    return _write(tmp_path / "states.csv", header[:n], [r[:n] for r in rows])


def test_full_plant_reproduces_the_mss_file(states_csv, tmp_path, capsys):
    out = tmp_path / "xdot.csv"
    code, stdout, err = _run(["model", "--plant", "full", "--states", str(states_csv), "--out", str(out)], capsys)
    assert code == 0, err
    assert "100 rows" in stdout
    got_h, got = _read(out)
    ref_h, ref = _read(REF)
    assert got_h == ref_h  # same 40 columns, same order
    assert [r[:22] for r in got] == [r[:22] for r in ref]  # inputs copied verbatim
    g = np.array([[float(v) for v in r[22:]] for r in got])
    e = np.array([[float(v) for v in r[22:]] for r in ref])
    err_abs = np.abs(g - e)
    assert np.all(err_abs <= np.maximum(1e-9 * np.abs(e), 1e-12)), err_abs.max()


def test_output_values_round_trip_exactly(states_csv, tmp_path, capsys):
    """Appended floats are written with repr: reading them back gives the same float64."""
    from auvtrack.models.npsauv import npsauv_params, npsauv_rhs

    out = tmp_path / "xdot.csv"
    assert _run(["model", "--plant", "full", "--states", str(states_csv), "--out", str(out)], capsys)[0] == 0
    _, rows = _read(out)
    x = np.array([float(v) for v in rows[5][:17]])
    ui = np.array([float(v) for v in rows[5][17:22]])
    expect = npsauv_rhs(0.0, x, ui, npsauv_params())
    np.testing.assert_array_equal([float(v) for v in rows[5][22:39]], expect)


def test_paper_plant(tmp_path, capsys):
    rng = np.random.default_rng(3)
    X = np.column_stack(
        [
            rng.uniform(0.5, 2, 5),
            rng.uniform(-0.2, 0.2, (5, 11)),
            rng.uniform(0, 300, 5),
            rng.uniform(-0.3, 0.3, (5, 3)),
        ]
    )
    src = _write(tmp_path / "p.csv", PAPER_IN_COLUMNS, [[repr(float(v)) for v in row] for row in X])
    out = tmp_path / "p_out.csv"
    code, _, err = _run(["model", "--plant", "paper", "--states", str(src), "--out", str(out)], capsys)
    assert code == 0, err
    header, rows = _read(out)
    assert tuple(header) == PAPER_IN_COLUMNS + PAPER_OUT_COLUMNS
    assert PAPER_OUT_COLUMNS[0] == "xdot_u" and PAPER_OUT_COLUMNS[-1] == "xdot_psi"
    P = paper_params(load_vehicle("nps-auv-ii-paper"), load_environment("paper"))
    for row, x in zip(rows, X):
        np.testing.assert_array_equal([float(v) for v in row[16:]], paper_rhs(0.0, x[:12], x[12:], P))


def _mutations(header, rows):
    """(description, header, rows, text expected in the message) for each user mistake."""
    h = list(header)
    yield "missing column", h[:-1], [r[:-1] for r in rows], "missing column 'ui_n_cmd'"
    yield "unknown column", h + ["bogus"], [r + ["1"] for r in rows], "unknown column 'bogus'"
    yield "output column", h + ["xdot_u"], [r + ["1"] for r in rows], "column 'xdot_u' is an output"
    yield "duplicate column", h + ["x_u"], [r + ["1"] for r in rows], "duplicate column 'x_u'"
    bad = [list(r) for r in rows]
    bad[2][3] = "abc"
    yield "non-numeric", h, bad, "line 4, column 'x_p': 'abc' is not a number"
    bad = [list(r) for r in rows]
    bad[0][0] = "nan"
    yield "nan", h, bad, "line 2, column 'x_u': 'nan' is not a finite number"
    bad = [list(r) for r in rows]
    bad[1] = bad[1][:-2]
    yield "ragged", h, bad, "line 3: 20 fields, the header has 22"
    yield "no rows", h, [], "no data rows"
    bad = [list(r) for r in rows]
    bad[0][0], bad[0][16] = "0.5", "-1500"  # reverse thrust outside the propeller model
    yield "propeller domain", h, bad, "data row 1: full model: propeller thrust coefficient Ct"


@pytest.mark.parametrize("case", range(9))
def test_user_mistakes_exit_2_with_one_line_and_no_file(case, states_csv, tmp_path, capsys):
    header, rows = _read(states_csv)
    desc, h, r, message = list(_mutations(header, rows[:5]))[case]
    src = _write(tmp_path / "bad.csv", h, r)
    out = tmp_path / "never.csv"
    code, stdout, err = _run(["model", "--plant", "full", "--states", str(src), "--out", str(out)], capsys)
    assert code == 2, desc
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("auvtrack: error: "), err
    assert message in lines[0], (desc, lines[0])
    assert str(src) in lines[0]
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "states.csv"]  # no temporary left


def test_missing_file_and_bad_option(tmp_path, capsys):
    out = tmp_path / "o.csv"
    code, _, err = _run(["model", "--plant", "full", "--states", str(tmp_path / "nope.csv"), "--out", str(out)], capsys)
    assert code == 2 and err.strip() == f"auvtrack: error: {tmp_path / 'nope.csv'}: file not found"
    code, _, err = _run(["model", "--plant", "warp", "--states", "a.csv", "--out", str(out)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "warp" in err
    assert not out.exists()


def test_paper_plant_rejects_full_columns(states_csv, tmp_path, capsys):
    out = tmp_path / "o.csv"
    code, _, err = _run(["model", "--plant", "paper", "--states", str(states_csv), "--out", str(out)], capsys)
    assert code == 2 and "unknown column 'x_u'" in err and "allowed: u, v, w" in err
    assert not out.exists()


def test_help_shows_an_example(capsys):
    code, out, _ = _run(["model", "--help"], capsys)
    assert code == 0 and "Example" in out and "auvtrack model --plant full --states" in out


def test_paper_model_reads_plans_csv_and_derives_delta_b(tmp_path, capsys):
    """`model` reads `plan`'s CSV as written (t copied, delta_b optional = -delta_s); the derivatives agree
    with the planner's own state_dot, an independent computation of (6) along the reference."""
    import numpy as np
    import pandas as pd

    from auvtrack.planning import builtin_scenario

    ref_csv = tmp_path / "ref.csv"
    assert (
        _run(
            [
                "plan",
                "--builtin",
                "paper-helix",
                "--out",
                str(ref_csv),
                "--duration",
                "4",
                "--dt",
                "0.5",
                "--mode",
                "consistent",
            ],
            capsys,
        )[0]
        == 0
    )
    out = tmp_path / "xdot.csv"
    code, _, err = _run(["model", "--plant", "paper", "--states", str(ref_csv), "--out", str(out)], capsys)
    assert code == 0, err
    df = pd.read_csv(out)
    ref = builtin_scenario("paper-helix").plan(duration=4.0, dt=0.5, mode="consistent")  # satisfies (6)
    xdot = df[list(PAPER_OUT_COLUMNS)].to_numpy()
    np.testing.assert_allclose(xdot, ref.state_dot, atol=1e-8)
    # without delta_b: the same derivatives
    pd.read_csv(ref_csv).drop(columns=["delta_b"]).to_csv(tmp_path / "nob.csv", index=False)
    out2 = tmp_path / "xdot2.csv"
    assert (
        _run(["model", "--plant", "paper", "--states", str(tmp_path / "nob.csv"), "--out", str(out2)], capsys)[0] == 0
    )
    np.testing.assert_array_equal(pd.read_csv(out2)[list(PAPER_OUT_COLUMNS)].to_numpy(), xdot)


def test_non_finite_model_output_exits_1_naming_the_row(tmp_path, capsys):
    src = tmp_path / "s.csv"
    src.write_text(
        ",".join(PAPER_IN_COLUMNS) + "\n" + ",".join(["1"] * 16) + "\n" + ",".join(["1e200"] + ["1"] * 15) + "\n"
    )
    out = tmp_path / "o.csv"
    code, _, err = _run(["model", "--plant", "paper", "--states", str(src), "--out", str(out)], capsys)
    assert code == 1 and "data row 2: non-finite" in err and not out.exists()

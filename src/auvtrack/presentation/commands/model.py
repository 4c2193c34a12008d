"""``auvtrack model``: evaluate a plant's right-hand side x_dot = f(x, u) for every row of a CSV file.

``--plant full`` (MSS npsauv.m model, ``auvtrack.models.npsauv``) reads the state and
command columns of ``tests/data/mss_npsauv_reference.csv``::

    x_u,x_v,x_w,x_p,x_q,x_r,x_xpos,x_ypos,x_zpos,x_phi,x_theta,x_psi,
    x_delta_r,x_delta_s,x_delta_bp,x_delta_bs,x_n_p,
    ui_delta_r_cmd,ui_delta_s_cmd,ui_delta_bp_cmd,ui_delta_bs_cmd,ui_n_cmd

and appends ``xdot_u .. xdot_n_p`` (17) and ``U``.  ``--plant paper`` (model (6),
``auvtrack.models.paper``) reads ``u,v,w,p,q,r,x,y,z,phi,theta,psi,T,delta_r,delta_s,delta_b``
and appends ``xdot_u .. xdot_psi`` (12).  SI units, radians, rpm for the shaft.

The input columns are copied verbatim; the appended values are written with ``repr`` (the
shortest string that reads back to the same float64).  Columns are strict: every input column
must be present, and no other column is allowed (a column named like an output is reported as
such).  Any problem is a ``ConfigError`` naming the file, line and
column; the CLI prints one line, exits 2, and writes no output file.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import click

from ...errors import AuvtrackError, ConfigError
from .._io import atomic_write_text

__all__ = [
    "command",
    "FULL_IN_COLUMNS",
    "FULL_OUT_COLUMNS",
    "PAPER_IN_COLUMNS",
    "PAPER_OUT_COLUMNS",
    "read_table",
    "evaluate_rows",
]

_FULL_STATE = (
    "u",
    "v",
    "w",
    "p",
    "q",
    "r",
    "xpos",
    "ypos",
    "zpos",
    "phi",
    "theta",
    "psi",
    "delta_r",
    "delta_s",
    "delta_bp",
    "delta_bs",
    "n_p",
)
FULL_IN_COLUMNS: tuple[str, ...] = tuple(f"x_{s}" for s in _FULL_STATE) + (
    "ui_delta_r_cmd",
    "ui_delta_s_cmd",
    "ui_delta_bp_cmd",
    "ui_delta_bs_cmd",
    "ui_n_cmd",
)
FULL_OUT_COLUMNS: tuple[str, ...] = tuple(f"xdot_{s}" for s in _FULL_STATE) + ("U",)

_PAPER_STATE = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi")
PAPER_IN_COLUMNS: tuple[str, ...] = _PAPER_STATE + ("T", "delta_r", "delta_s", "delta_b")
PAPER_OUT_COLUMNS: tuple[str, ...] = tuple(f"xdot_{s}" for s in _PAPER_STATE)


def read_table(
    path,
    required: tuple[str, ...],
    outputs: tuple[str, ...],
    *,
    extra: tuple[str, ...] = (),
    derived: dict | None = None,
):
    """Read a CSV of floats with exactly the columns ``required`` (any order).

    ``extra`` columns are allowed and copied (``t`` of ``auvtrack plan``'s CSV); a column of ``derived``
    (name -> function of the row's other required values by name) may be absent and is then computed
    (``delta_b = -delta_s``, as the planner and the controllers use it).

    Returns
    -------
    header : list of str
    raw_rows : list of list of str
        The fields as written (copied verbatim to the output).
    values : list of list of float
        Per row, the values of ``required`` in that order.

    Raises
    ------
    ConfigError
        Missing file, undecodable text, duplicate / missing / unknown / output-named columns,
        ragged rows, non-numeric or non-finite values, no data rows.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a CSV file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not UTF-8 text, expected a CSV file") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
    except StopIteration:
        raise ConfigError(f"{path}: empty file; expected a header line with {', '.join(required)}") from None
    header = [h.strip() for h in header]
    seen = set()
    for name in header:
        if name in seen:
            raise ConfigError(f"{path}: duplicate column '{name}'")
        seen.add(name)
    for name in header:
        if name in outputs:
            raise ConfigError(
                f"{path}: column '{name}' is an output of this plant; remove the output columns (they are appended)"
            )
        if name not in required and name not in extra:
            raise ConfigError(
                f"{path}: unknown column '{name or '<empty>'}'; allowed: {', '.join((*required, *extra))}"
            )
    derived = {k: v for k, v in (derived or {}).items() if k not in seen}
    missing = [c for c in required if c not in seen and c not in derived]
    if missing:
        raise ConfigError(
            f"{path}: missing column '{missing[0]}' ({len(missing)} missing); required: {', '.join(required)}"
        )
    present = [c for c in required if c not in derived]
    index = [header.index(c) for c in present]
    raw_rows, values = [], []
    for row in reader:
        line = reader.line_num
        if not row or all(not f.strip() for f in row):
            continue
        if len(row) != len(header):
            raise ConfigError(f"{path} line {line}: {len(row)} fields, the header has {len(header)}")
        got = {}
        for j, col in zip(index, present):
            field = row[j].strip()
            try:
                val = float(field)
            except ValueError:
                raise ConfigError(f"{path} line {line}, column '{col}': {field!r} is not a number") from None
            if not math.isfinite(val):
                raise ConfigError(f"{path} line {line}, column '{col}': {field!r} is not a finite number")
            got[col] = val
        for col, fn in derived.items():
            got[col] = fn(got)
        vals = [got[c] for c in required]
        raw_rows.append(row)
        values.append(vals)
    if not values:
        raise ConfigError(f"{path}: no data rows after the header")
    return header, raw_rows, values


def evaluate_rows(plant: str, values, *, vehicle=None, environment=None, variant: str = "mss"):
    """x_dot (and U for the full plant) of every row: list of lists of floats, output column order."""
    import numpy as np

    from ...vehicles import load_environment, load_vehicle

    if plant == "full":
        from ...models.npsauv import npsauv_params, npsauv_rhs, npsauv_speed

        veh = load_vehicle(vehicle or "nps-auv-ii-mss")
        env = load_environment(environment or veh.default_environment)
        P = npsauv_params(veh, env, variant=variant)

        def f(vals):
            x, ui = np.array(vals[:17]), np.array(vals[17:])
            return [*npsauv_rhs(0.0, x, ui, P).tolist(), npsauv_speed(x)]
    else:
        from ...models.paper import paper_params, paper_rhs

        veh = load_vehicle(vehicle or "nps-auv-ii-paper")
        env = load_environment(environment or veh.default_environment)
        P = paper_params(veh, env)

        def f(vals):
            return paper_rhs(0.0, np.array(vals[:12]), np.array(vals[12:]), P).tolist()

    out = []
    for k, vals in enumerate(values):
        try:
            out.append(f(vals))
        except AuvtrackError as exc:
            raise type(exc)(f"data row {k + 1}: {exc}") from None
    return out


@click.command("model")
@click.option(
    "--plant",
    type=click.Choice(["full", "paper"]),
    required=True,
    help="full: MSS npsauv.m (17 states, 5 commands); paper: model (6) (12 states, 4 inputs).",
)
@click.option(
    "--states",
    "states",
    required=True,
    type=click.Path(dir_okay=False),
    help="Input CSV with the plant's state and input columns.",
)
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False), help="Output CSV file.")
@click.option(
    "--vehicle",
    default=None,
    metavar="NAME|PATH",
    help="Vehicle (default nps-auv-ii-mss for full, nps-auv-ii-paper for paper).",
)
@click.option(
    "--environment",
    default=None,
    metavar="NAME",
    help="Environment (default: the vehicle's, mss rho = 1025 or paper rho = 1000).",
)
@click.option(
    "--variant",
    type=click.Choice(["mss", "corrected"]),
    default="mss",
    show_default=True,
    help="Full plant only: npsauv.m signs, or Newton-Euler heave/pitch and strip-moment signs.",
)
@click.option("--force", is_flag=True, help="Replace an existing --out file.")
def command(plant, states, out, vehicle, environment, variant, force):
    """Evaluate x_dot = f(x, u) of a plant for every row of --states and write --out.

    \b
    full:  in  x_u..x_n_p (17), ui_delta_r_cmd..ui_n_cmd (5)   [SI, rad, rpm]
           out xdot_u..xdot_n_p (17), U
    paper: in  u,v,w,p,q,r,x,y,z,phi,theta,psi,T,delta_r,delta_s[,delta_b][,t]
           out xdot_u..xdot_psi (12)   (delta_b = -delta_s when absent: reads `plan`'s CSV)
    Input columns are copied verbatim, outputs appended with full float64 precision.
    Exit 1 when an output is non-finite (the row is named, nothing is written).

    \b
    Example:
      auvtrack model --plant full --states states.csv --out xdot.csv
      auvtrack model --plant paper --states paper_states.csv --out paper_xdot.csv
    """
    if plant == "paper" and variant != "mss":
        raise click.UsageError("--variant applies to --plant full only")
    required, outputs = (
        (FULL_IN_COLUMNS, FULL_OUT_COLUMNS) if plant == "full" else (PAPER_IN_COLUMNS, PAPER_OUT_COLUMNS)
    )
    from .._outdir import check_output_file

    check_output_file(out, inputs=[states], force=force)
    extra, derived = ((), None) if plant == "full" else (("t",), {"delta_b": lambda r: -r["delta_s"]})
    header, raw_rows, values = read_table(states, required, outputs, extra=extra, derived=derived)
    import numpy as np

    try:
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below, by row
            results = evaluate_rows(plant, values, vehicle=vehicle, environment=environment, variant=variant)
    except AuvtrackError as exc:
        raise type(exc)(f"{states}: {exc}") from None
    for k, res in enumerate(results):
        bad = [name for name, v in zip(outputs, res) if not math.isfinite(v)]
        if bad:  # the model is outside its domain there: a result, not a file to write
            click.echo(
                f"auvtrack: error: {states} data row {k + 1}: non-finite {', '.join(bad)} "
                f"({res[outputs.index(bad[0])]!r}); the plant is outside its domain there; nothing written",
                err=True,
            )
            raise click.exceptions.Exit(1)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([*header, *outputs])
    for row, res in zip(raw_rows, results):
        writer.writerow([*row, *(repr(float(v)) for v in res)])
    atomic_write_text(out, buf.getvalue())
    click.echo(f"auvtrack model: {len(raw_rows)} rows of the {plant} plant -> {out}")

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
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import click

from ...errors import AuvtrackError, ConfigError
from .._io import atomic_write_text

__all__ = [
    "command",
    "FULL_IN_COLUMNS",
    "FULL_OUT_COLUMNS",
    "PAPER_IN_COLUMNS",
    "PAPER_OUT_COLUMNS",
    "REMUS_IN_COLUMNS",
    "REMUS_OUT_COLUMNS",
    "MODEL_FORMS",
    "ModelForm",
    "model_form",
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

REMUS_CURRENT_COLUMNS: tuple[str, ...] = ("Vc", "betaVc", "w_c")
REMUS_IN_COLUMNS: tuple[str, ...] = (
    tuple(f"x_{s}" for s in _FULL_STATE[:12]) + ("ui_delta_r", "ui_delta_s", "ui_n") + REMUS_CURRENT_COLUMNS
)
REMUS_OUT_COLUMNS: tuple[str, ...] = tuple(f"xdot_{s}" for s in _FULL_STATE[:12]) + ("U",)


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, expected a CSV file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not UTF-8 text, expected a CSV file") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from None


def _parquet_as_csv(path: Path) -> str:
    """A Parquet table of numbers as the CSV text ``read_table`` parses (floats written with ``repr``)."""
    if not path.exists():
        raise ConfigError(f"{path}: file not found")
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises several types for a file that is not Parquet
        raise ConfigError(f"{path}: not a readable Parquet file ({type(exc).__name__})") from None
    columns = table.column_names
    data = [table.column(c).to_pylist() for c in columns]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in zip(*data):
        writer.writerow(["" if v is None else repr(float(v)) if isinstance(v, (int, float)) else str(v) for v in row])
    return buf.getvalue()


def _check_header(path: Path, header: list[str], required, outputs, extra, derived) -> dict:
    """Raise on duplicate / output-named / unknown / missing columns; the ``derived`` still to compute."""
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
    return derived


def _row_values(path: Path, line: int, row: list[str], index, present, required, derived) -> list[float]:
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
    return [got[c] for c in required]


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
    (``delta_b = -delta_s``, as the planner and the controllers use it; the REMUS current, 0).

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
    text = _parquet_as_csv(path) if path.suffix.lower() == ".parquet" else _read_text(path)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
    except StopIteration:
        raise ConfigError(f"{path}: empty file; expected a header line with {', '.join(required)}") from None
    header = [h.strip() for h in header]
    derived = _check_header(path, header, required, outputs, extra, derived)
    present = [c for c in required if c not in derived]
    index = [header.index(c) for c in present]
    raw_rows, values = [], []
    for row in reader:
        if not row or all(not f.strip() for f in row):
            continue
        if len(row) != len(header):
            raise ConfigError(f"{path} line {reader.line_num}: {len(row)} fields, the header has {len(header)}")
        values.append(_row_values(path, reader.line_num, row, index, present, required, derived))
        raw_rows.append(row)
    if not values:
        raise ConfigError(f"{path}: no data rows after the header")
    return header, raw_rows, values


def _nps_function(veh, environment, variant):
    import numpy as np

    from ...models.npsauv import npsauv_params, npsauv_rhs, npsauv_speed
    from ...vehicles import load_environment

    P = npsauv_params(veh, load_environment(environment or veh.default_environment), variant=variant)

    def f(vals):
        x, ui = np.array(vals[:17]), np.array(vals[17:])
        return [*npsauv_rhs(0.0, x, ui, P).tolist(), npsauv_speed(x)]

    return f


def _fossen_function(veh, environment, variant):
    from ...models.remus100 import remus100_dynamics, remus100_params

    P = remus100_params(veh)

    def f(vals):
        xdot, U = remus100_dynamics(vals[:12], vals[12:15], P, vals[15], vals[16], vals[17])
        return [*xdot.tolist(), U]

    return f


def _paper_function(veh, environment, variant):
    import numpy as np

    from ...models.paper import paper_params, paper_rhs
    from ...vehicles import load_environment

    P = paper_params(veh, load_environment(environment or veh.default_environment))

    def f(vals):
        return paper_rhs(0.0, np.array(vals[:12]), np.array(vals[12:]), P).tolist()

    return f


class ModelForm(NamedTuple):
    """What ``auvtrack model`` reads and writes for one registered plant, and its right-hand side.

    ``required``/``outputs``/``extra``/``derived`` as :func:`read_table`; ``function(vehicle, environment,
    variant)`` returns the row function (input values in ``required`` order -> output values);
    ``environment``: whether ``--environment`` applies (False: the vehicle file holds its water)."""

    required: tuple[str, ...]
    outputs: tuple[str, ...]
    extra: tuple[str, ...]
    derived: dict[str, Callable[[dict[str, float]], float]] | None
    function: Callable[[Any, str | None, str], Callable[[list[float]], list[float]]]
    environment: bool = True


MODEL_FORMS: dict[str, ModelForm] = {
    "paper": ModelForm(
        PAPER_IN_COLUMNS, PAPER_OUT_COLUMNS, ("t",), {"delta_b": lambda r: -r["delta_s"]}, _paper_function
    ),
    "npsauv": ModelForm(FULL_IN_COLUMNS, FULL_OUT_COLUMNS, (), None, _nps_function),
    "remus100": ModelForm(
        REMUS_IN_COLUMNS,
        REMUS_OUT_COLUMNS,
        (),
        {c: (lambda r: 0.0) for c in REMUS_CURRENT_COLUMNS},
        _fossen_function,
        environment=False,
    ),
}
"""Registered plant (``auvtrack.simulation.plants``) -> its ``auvtrack model`` form.  ``--plant paper`` is
plant ``paper``; ``--plant full`` the full plant the plant registry holds for the vehicle's model family."""


def model_form(plant: str, vehicle: str | None) -> tuple[Any, Any, ModelForm]:
    """(plant definition, loaded vehicle, model form) of ``--plant`` with ``--vehicle`` (default: the registered
    plant's default vehicle).

    Raises ``ConfigError`` when the vehicle's family has no such plant: no full plant registered for it, or no
    model (6) coefficients for ``--plant paper``."""
    from ...simulation.plants import FULL, get_plant, resolve_plant  # the package registers the built-in plants
    from ...vehicles import Vehicle, load_any_vehicle, vehicle_family_of

    name = FULL if plant == "full" else plant
    default = resolve_plant(name, None)[0].default_vehicle if vehicle is None else vehicle
    veh = load_any_vehicle(default)
    family = vehicle_family_of(veh)
    if name == FULL:
        try:
            definition = resolve_plant(FULL, veh)[0]
        except ConfigError as exc:
            raise ConfigError(f"vehicle '{veh.name}' (family {family}): {exc}; use --plant paper") from None
    else:
        definition = get_plant(name)
        if not isinstance(veh, Vehicle):  # model (6)'s coefficients are the tables of a ``Vehicle``
            raise ConfigError(
                f"vehicle '{veh.name}' (family {family}) has no model (6) coefficients; use its design model "
                f"(auvtrack design-model --vehicle {default} --out DESIGN.toml, then --vehicle DESIGN.toml)"
            )
    if definition.name not in MODEL_FORMS:
        raise ConfigError(
            f"`auvtrack model` has no column form for plant {definition.name!r}; it has: {', '.join(MODEL_FORMS)}"
        )
    return definition, veh, MODEL_FORMS[definition.name]


def evaluate_rows(plant: str, values, *, vehicle=None, environment=None, variant: str = "mss"):
    """x_dot (and U for the full plants) of every row: list of lists of floats, output column order."""
    _, veh, form = model_form(plant, vehicle)
    f = form.function(veh, environment, variant)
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
    help="full: the vehicle's full plant (NPS AUV II: MSS npsauv.m, 17 states, 5 commands; REMUS 100: "
    "MSS remus100.m, 12 states, 3 commands); paper: model (6) (12 states, 4 inputs).",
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
    help="Shipped vehicle name or vehicle TOML path (default nps-auv-ii-mss for full, nps-auv-ii-paper for paper).",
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
    full, NPS AUV II (npsauv):
           in  x_u..x_n_p (17), ui_delta_r_cmd..ui_n_cmd (5)   [SI, rad, rpm]
           out xdot_u..xdot_n_p (17), U
    full, REMUS 100 (--vehicle remus100-mss, fossen-matrix):
           in  x_u..x_psi (12), ui_delta_r, ui_delta_s, ui_n [, Vc, betaVc, w_c (default 0)]
           out xdot_u..xdot_psi (12), U
    paper: in  u,v,w,p,q,r,x,y,z,phi,theta,psi,T,delta_r,delta_s[,delta_b][,t]
           out xdot_u..xdot_psi (12)   (delta_b = -delta_s when absent: reads `plan`'s CSV)
    Input columns are copied verbatim, outputs appended with full float64 precision.
    --states may also be a Parquet file (.parquet) with the same columns; --out is CSV.
    Exit 1 when an output is non-finite (the row is named, nothing is written).

    \b
    Example:
      auvtrack model --plant full --states states.csv --out xdot.csv
      auvtrack model --vehicle remus100-mss --plant full --states in.csv --out out.csv
      auvtrack model --plant paper --states paper_states.csv --out paper_xdot.csv
    """
    definition, _, form = model_form(plant, vehicle)
    if variant != "mss" and variant not in definition.variants:
        raise click.UsageError(f"--variant applies to a plant with variants; plant {definition.name!r} has none")
    if environment is not None and not form.environment:
        raise click.UsageError(
            f"--environment does not apply to plant {definition.name!r} (the vehicle file holds its water)"
        )
    required, outputs, extra, derived = form.required, form.outputs, form.extra, form.derived
    from .._outdir import check_output_file

    check_output_file(out, inputs=[states], force=force)
    header, raw_rows, values = read_table(states, required, outputs, extra=extra, derived=derived)
    import numpy as np

    try:
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below, by row
            results = evaluate_rows(plant, values, vehicle=vehicle, environment=environment, variant=variant)
    except AuvtrackError as exc:
        raise type(exc)(f"{states}: {exc}") from None
    _check_finite(states, outputs, results)
    _write(out, header, outputs, raw_rows, results)
    click.echo(f"auvtrack model: {len(raw_rows)} rows of the {plant} plant -> {out}")


def _check_finite(states, outputs, results) -> None:
    for k, res in enumerate(results):
        bad = [name for name, v in zip(outputs, res) if not math.isfinite(v)]
        if bad:  # the model is outside its domain there: a result, not a file to write
            click.echo(
                f"auvtrack: error: {states} data row {k + 1}: non-finite {', '.join(bad)} "
                f"({res[outputs.index(bad[0])]!r}); the plant is outside its domain there; nothing written",
                err=True,
            )
            raise click.exceptions.Exit(1)


def _write(out, header, outputs, raw_rows, results) -> None:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([*header, *outputs])
    for row, res in zip(raw_rows, results):
        writer.writerow([*row, *(repr(float(v)) for v in res)])
    atomic_write_text(out, buf.getvalue())

"""A run's time series on disk: ``timeseries.parquet`` (default) or ``timeseries.csv``, one writer, one reader.

Every command that writes a run's time series (``simulate``, ``reproduce``, ``campaign rerun``) calls
``write_timeseries``; every reader (``auvtrack report``, ``presentation.report.load_run``, scripts) calls
``read_timeseries``/``find_timeseries``.  Both formats hold the same columns in the same order,
``auvtrack.analysis.reproduction.TIMESERIES_COLUMNS`` (SI units, radians, float64):

* Parquet keeps every float64 bit (zstd-compressed; the 300 s Section IV run is 20 MB as CSV, and
  tests/unit/test_timeseries_format.py checks that a run's Parquet file is under half its CSV);
* CSV prints 17 significant digits, so it reads back to the same float64 values too.

pyarrow and pandas are imported only when a file is written or read.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..analysis.reproduction import TIMESERIES_COLUMNS
from ..errors import ConfigError
from ._io import atomic_write, atomic_write_text

__all__ = [
    "FORMATS",
    "DEFAULT_FORMAT",
    "FILENAMES",
    "TIMESERIES_COLUMNS",
    "timeseries_csv",
    "write_timeseries",
    "find_timeseries",
    "has_timeseries",
    "read_timeseries",
    "format_option",
]

FORMATS = ("parquet", "csv")
DEFAULT_FORMAT = "parquet"
FILENAMES = {"parquet": "timeseries.parquet", "csv": "timeseries.csv"}
"""File name of a run's time series, per format."""


def format_option():
    """The ``--format parquet|csv`` click option of every command that writes a time series."""
    import click

    return click.option(
        "--format",
        "series_format",
        type=click.Choice(FORMATS),
        default=DEFAULT_FORMAT,
        show_default=True,
        help="File format of each run's time series (timeseries.parquet or timeseries.csv).",
    )


def _table(ts, columns=TIMESERIES_COLUMNS) -> np.ndarray:
    missing = [c for c in columns if c not in ts]
    if missing:
        raise ValueError(f"time series lacks column(s) {', '.join(missing)}")
    return np.column_stack([np.asarray(ts[c], dtype=np.float64) for c in columns])


def timeseries_csv(ts, extra_columns: tuple[str, ...] = ()) -> str:
    """CSV text of a time series (mapping column -> (N,) array): ``TIMESERIES_COLUMNS`` (then
    ``extra_columns``), 17 significant digits."""
    columns = TIMESERIES_COLUMNS + tuple(extra_columns)
    buf = io.StringIO()
    buf.write(",".join(columns) + "\n")
    np.savetxt(buf, _table(ts, columns), delimiter=",", fmt="%.17g")
    return buf.getvalue()


def write_timeseries(directory, ts, fmt: str = DEFAULT_FORMAT, *, extra_columns: tuple[str, ...] = ()) -> Path:
    """Write ``directory/timeseries.<fmt>`` atomically and return its path.

    ``extra_columns`` of ``ts`` are written after ``TIMESERIES_COLUMNS`` (e.g. a path-following
    run's ``y_e``, ``z_e``).  A time series of the other format left in ``directory`` by an earlier
    run is removed, so a directory never holds two different series.
    """
    columns = TIMESERIES_COLUMNS + tuple(extra_columns)
    if fmt not in FORMATS:
        raise ConfigError(f"time series format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    directory = Path(directory)
    path = directory / FILENAMES[fmt]
    if fmt == "csv":
        atomic_write_text(path, timeseries_csv(ts, extra_columns))
    else:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = _table(ts, columns)
        arrow = pa.table({c: table[:, i] for i, c in enumerate(columns)})
        with atomic_write(path, "wb") as fh:
            pq.write_table(arrow, fh, compression="zstd")
    for other, name in FILENAMES.items():
        if other != fmt:
            (directory / name).unlink(missing_ok=True)
    return path


def find_timeseries(directory) -> Path | None:
    """The time series file of a run directory (``timeseries.parquet`` or ``timeseries.csv``), None if absent.

    Raises ConfigError when both are present (which one is the run's is unknowable).
    """
    directory = Path(directory)
    found = [directory / n for n in FILENAMES.values() if (directory / n).exists()]
    if len(found) > 1:
        raise ConfigError(
            f"{directory}: holds both {found[0].name} and {found[1].name}; remove the one this run did not write"
        )
    return found[0] if found else None


def has_timeseries(directory) -> bool:
    """True when ``directory`` holds a ``timeseries.parquet`` or ``timeseries.csv``."""
    directory = Path(directory)
    return any((directory / n).exists() for n in FILENAMES.values())


def _read_frame(path: Path):
    import pandas as pd

    if path.suffix.lower() == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            return pq.read_table(path).to_pandas()
        except (OSError, pa.ArrowException) as exc:
            raise ConfigError(
                f"{path}: not a readable Parquet file ({str(exc).splitlines()[0]}); "
                "regenerate it with `auvtrack reproduce` or `auvtrack simulate`"
            ) from None
    try:
        return pd.read_csv(path)
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ConfigError(
            f"{path}: not a readable CSV file ({str(exc).splitlines()[0]}); "
            "regenerate it with `auvtrack reproduce` or `auvtrack simulate`"
        ) from None


def read_timeseries(path) -> dict:
    """Read a time series file (``.parquet`` or ``.csv``, or a run directory holding one).

    Returns
    -------
    dict column -> (N,) float64 array
        The ``TIMESERIES_COLUMNS`` (further columns in the file are ignored).

    Raises
    ------
    ConfigError
        Missing file or column, unreadable file, a non-numeric cell (named by column and row),
        fewer than 2 rows, or ``t`` not finite and strictly increasing.
    """
    path = Path(path)
    if path.is_dir():
        found = find_timeseries(path)
        if found is None:
            raise ConfigError(f"{path}: no {' or '.join(FILENAMES.values())}")
        path = found
    if not path.is_file():
        raise ConfigError(f"{path}: missing; a run directory needs {' or '.join(FILENAMES.values())}")
    import pandas as pd

    frame = _read_frame(path)
    missing = [c for c in TIMESERIES_COLUMNS if c not in frame.columns]
    if missing:
        raise ConfigError(
            f"{path}: missing column(s) {', '.join(missing)}; a time series needs {', '.join(TIMESERIES_COLUMNS)}"
        )
    if len(frame) < 2:
        raise ConfigError(f"{path}: has {len(frame)} data row(s); at least 2 are needed")
    columns = {}
    for name in TIMESERIES_COLUMNS:
        values = pd.to_numeric(frame[name], errors="coerce").to_numpy(dtype=np.float64)
        bad = np.isnan(values) & frame[name].notna().to_numpy()
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ConfigError(f"{path}: column {name!r} row {row + 1} is not a number ({frame[name].iloc[row]!r})")
        columns[name] = values
    t = columns["t"]
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
        raise ConfigError(f"{path}: column 't' must be finite and strictly increasing")
    return columns

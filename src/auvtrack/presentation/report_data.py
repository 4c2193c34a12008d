"""Reading a run directory for the HTML report (``report.py``): variants, their time series and summaries.

A run directory holds one sub-directory per controller/plant variant (``VARIANT/timeseries.parquet`` or
``.csv`` and ``VARIANT/summary.json``), or is itself one variant; see ``auvtrack.presentation.report``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ._html import is_number
from .timeseries import find_timeseries, has_timeseries, read_timeseries

__all__ = ["SUMMARY_KEYS", "CLAIM_KEYS", "VariantRun", "load_run", "find_key"]

#: Keys ``summary.json`` must have.
SUMMARY_KEYS = (
    "variant",
    "plant",
    "status",
    "final_position_error_m",
    "final_euler_error_deg",
    "max_position_error_m",
    "rudder_saturated_fraction",
    "claims",
)
#: Keys of each entry of ``summary["claims"]``.
CLAIM_KEYS = ("claim", "paper", "measured", "holds")


def find_key(obj, key):
    """Depth-first search for ``key`` in nested dicts; None if absent."""
    if isinstance(obj, dict):
        if key in obj:
            return obj[key]
        for value in obj.values():
            found = find_key(value, key)
            if found is not None:
                return found
    return None


@dataclass(frozen=True)
class VariantRun:
    """One variant of a run directory, as read from disk.

    Attributes
    ----------
    name : str
        Directory name of the variant.
    columns : dict of str -> (N,) float64 array
        The time series columns (``TIMESERIES_COLUMNS``), SI units and radians.
    summary : dict
        The parsed ``summary.json``.
    """

    name: str
    columns: dict = field(repr=False)
    summary: dict = field(repr=False)

    @property
    def t(self) -> np.ndarray:
        return self.columns["t"]

    @property
    def fin_limit_deg(self) -> float | None:
        """Fin deflection limit from the summary (``fin_limit_deg`` or ``fin_limit_rad``, any depth)."""
        deg = find_key(self.summary, "fin_limit_deg")
        if is_number(deg):
            return float(deg)
        rad = find_key(self.summary, "fin_limit_rad")
        if is_number(rad):
            return math.degrees(float(rad))
        return None

    @property
    def thrust_limit_N(self) -> float | None:
        value = find_key(self.summary, "thrust_limit_N")
        return float(value) if is_number(value) else None


def _read_summary(path: Path) -> dict:
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(summary, dict):
        raise ConfigError(f"{path}: must hold a JSON object, not {type(summary).__name__}")
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise ConfigError(
            f"{path}: missing key(s) {', '.join(missing)}; a summary.json needs {', '.join(SUMMARY_KEYS)}"
        )
    claims = summary["claims"]
    if not isinstance(claims, list):
        raise ConfigError(f"{path}: 'claims' must be a list of objects with keys {', '.join(CLAIM_KEYS)}")
    for i, claim in enumerate(claims):
        if not isinstance(claim, dict) or any(k not in claim for k in CLAIM_KEYS):
            raise ConfigError(f"{path}: claims[{i}] must be an object with keys {', '.join(CLAIM_KEYS)}")
    return summary


def _read_variant(directory: Path) -> VariantRun:
    series_path, json_path = find_timeseries(directory), directory / "summary.json"
    if series_path is None:
        raise ConfigError(
            f"{directory}: missing timeseries.parquet (or timeseries.csv); each variant directory "
            "needs a time series and summary.json"
        )
    if not json_path.is_file():
        raise ConfigError(
            f"{json_path}: missing; each variant directory needs timeseries.parquet "
            "(or timeseries.csv) and summary.json"
        )
    return VariantRun(name=directory.name, columns=read_timeseries(series_path), summary=_read_summary(json_path))


def load_run(run_dir) -> tuple[VariantRun, ...]:
    """Read every variant of a run directory.

    Parameters
    ----------
    run_dir : str or Path
        Directory with ``VARIANT/timeseries.parquet`` (or ``.csv``) and ``VARIANT/summary.json``
        (or those two files directly).

    Returns
    -------
    tuple of VariantRun
        Sorted by directory name.

    Raises
    ------
    ConfigError
        The directory does not exist, holds no variant, or a file is missing or malformed
        (the message names the file and what is wrong).
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: no such run directory; create one with `auvtrack reproduce --out {run_dir}`")
    if has_timeseries(run_dir) or (run_dir / "summary.json").exists():
        return (_read_variant(run_dir),)
    from ._outdir import written_files

    listed = written_files(run_dir)  # what the run that wrote the directory produced, when it says
    candidates = sorted(
        d
        for d in run_dir.iterdir()
        if d.is_dir()
        and not d.is_symlink()  # a symlinked subdirectory is not followed
        and (has_timeseries(d) or (d / "summary.json").exists())
        and (listed is None or f"{d.name}/summary.json" in listed)
    )
    if not candidates:
        raise ConfigError(
            f"{run_dir}: no variant directories with a time series and summary.json; "
            "create them with `auvtrack reproduce`"
        )
    return tuple(_read_variant(d) for d in candidates)

"""Named parameter records: a ``typing.NamedTuple`` of floats as a numpy structured array.

Kernels take their parameters as named records (``P.r3_Ndr``).  A single run passes the
NamedTuple itself (numba compiles NamedTuples); a batch passes a structured array with one row
per run, whose fields are the NamedTuple's fields in order (``P[b].r3_Ndr`` compiles too).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

__all__ = ["record_dtype", "record_array"]


def record_dtype(record_type: Any) -> np.dtype[Any]:
    """Structured dtype with one float64 field per field of a NamedTuple class (same names, same order)."""
    return np.dtype([(name, np.float64) for name in record_type._fields])


def record_array(record_type: Any, records: Iterable[Any]) -> np.ndarray:
    """(B,) structured array of NamedTuple records of ``record_type`` (each row one run's parameters)."""
    rows = [tuple(r) for r in records]
    for r in rows:
        if len(r) != len(record_type._fields):
            raise ValueError(
                f"record of {len(r)} values given for {record_type.__name__} with {len(record_type._fields)} fields"
            )
    return np.array(rows, dtype=record_dtype(record_type))

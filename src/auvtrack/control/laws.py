"""Registry of the control laws: ``control_step`` picks a law by the type of its named gains record.

A controller is "a compiled step function plus its named parameters": each law registers a step
function with the uniform signature

    step(x, ref, ref_dot, cparams, gains, variant, cstate, dt, out_tau) -> V (float, NaN if none)

under the field names of its gains record (``auvtrack.control.gains.BacksteppingGainsRecord``,
``auvtrack.control.pid_los_law.PidLosGainsRecord``).  ``control_step()`` dispatches on
those names: in Python by the record's ``_fields``, inside numba at compile time (an
``overload``), for a NamedTuple (one run) or a structured-array row (a batch).  The simulation
loops call ``control_step()`` and know no law; a new law registers here (or calls
``register_law()``) and needs no change in ``simulation/``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import types
from numba.extending import overload, register_jitable

from .backstepping_law import backstepping_control
from .gains import BacksteppingGainsRecord
from .pid_los_law import PidLosGainsRecord, pid_los_control

__all__ = ["LAWS", "register_law", "control_step"]


@register_jitable
def _backstepping_step(
    x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, variant: Any, cstate: Any, dt: Any, out_tau: Any
) -> Any:
    return backstepping_control(x, ref, ref_dot, cparams, gains, variant, out_tau)


@register_jitable
def _pid_los_step(
    x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, variant: Any, cstate: Any, dt: Any, out_tau: Any
) -> Any:
    return pid_los_control(x, ref, ref_dot, cparams, gains, cstate, dt, out_tau)


LAWS: dict[tuple[str, ...], Callable[..., Any]] = {}
"""Gains-record field names -> step function (uniform signature, module docstring)."""


def register_law(gains_fields: tuple[str, ...], step: Callable[..., Any]) -> None:
    """Register a law's step function under the field names of its gains record."""
    if gains_fields in LAWS and LAWS[gains_fields] is not step:
        raise ValueError(f"a law is already registered for gains fields {gains_fields}")
    LAWS[gains_fields] = step


register_law(tuple(BacksteppingGainsRecord._fields), _backstepping_step)
register_law(tuple(PidLosGainsRecord._fields), _pid_los_step)


def _fields_of(t: Any) -> tuple[str, ...] | None:
    """Field names of a numba NamedTuple or Record type (None for anything else)."""
    if isinstance(t, types.BaseNamedTuple):
        return tuple(t.instance_class._fields)  # type: ignore[attr-defined]
    if isinstance(t, types.Record):
        return tuple(t.dtype.names or ())
    return None


def control_step(
    x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, variant: Any, cstate: Any, dt: Any, out_tau: Any
) -> Any:
    """Evaluate the law whose gains record ``gains`` is; writes the unsaturated command, returns V (or NaN)."""
    fields = tuple(gains._fields) if hasattr(gains, "_fields") else tuple(gains.dtype.names)
    return LAWS[fields](x, ref, ref_dot, cparams, gains, variant, cstate, dt, out_tau)


@overload(control_step)
def _control_step_overload(
    x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, variant: Any, cstate: Any, dt: Any, out_tau: Any
) -> Any:
    step = LAWS.get(_fields_of(gains) or ())
    if step is None:
        return None

    def impl(
        x: Any, ref: Any, ref_dot: Any, cparams: Any, gains: Any, variant: Any, cstate: Any, dt: Any, out_tau: Any
    ) -> Any:
        return step(x, ref, ref_dot, cparams, gains, variant, cstate, dt, out_tau)

    return impl

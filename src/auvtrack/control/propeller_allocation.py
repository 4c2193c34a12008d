"""Thrust and fin allocation of the law ``constrained``, one implementation per model family.

The law (:func:`auvtrack.control.constrained_kernel.constrained_control`) computes unlimited
model-(6) demands (T, delta_r, delta_s) and hands them to :func:`allocate` together with the
plant's propeller record.  Each model family registers an allocator under the field names of its
record (like the law registry :mod:`auvtrack.control.laws`):

* NPS AUV II (``models.npsauv``): record ``constrained_kernel.Propeller``, allocator
  ``constrained_kernel.allocate_npsauv`` (registered by that module);
* REMUS 100 / Fossen matrix form (``models.remus100``): record
  ``remus_allocation.RemusPropeller``, allocator ``remus_allocation.allocate_remus``.

Uniform signature::

    allocate(T0, dr0, ds0, x, n_prev, dr_prev, ds_prev, dt, md, pr)
        -> (n_rpm, delta_r, delta_s, T_achieved, T_lo, T_hi)

``T0, dr0, ds0`` are the law's demands in its model (6) (``md``, a ``PaperParams``); the commands
returned are the plant's own (shaft speed [rpm], rudder and stern-plane angles [rad]) inside the
actuator ranges and rates; ``T_achieved`` is the model-(6) thrust those commands give (for the
compensating signal) and ``[T_lo, T_hi]`` the thrust range at full shaft authority (for the surge
command filter).  In Python :func:`allocate` dispatches on ``pr._fields``; inside numba an
``overload`` picks the allocator at compile time, so a loop compiled for one family contains only
that family's code and NPS results do not depend on the REMUS code.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from numba import types
from numba.extending import overload

__all__ = ["ALLOCATORS", "register_allocator", "allocate"]

ALLOCATORS: dict[tuple[str, ...], Callable[..., Any]] = {}
"""Propeller-record field names -> allocator (uniform signature, module docstring)."""


def register_allocator(record_fields: tuple[str, ...], allocator: Callable[..., Any]) -> None:
    """Register a model family's allocator under the field names of its propeller record."""
    if record_fields in ALLOCATORS and ALLOCATORS[record_fields] is not allocator:
        raise ValueError(f"an allocator is already registered for record fields {record_fields}")
    ALLOCATORS[record_fields] = allocator


def allocate(
    T0: Any, dr0: Any, ds0: Any, x: Any, n_prev: Any, dr_prev: Any, ds_prev: Any, dt: Any, md: Any, pr: Any
) -> Any:
    """Allocate the demands with the allocator registered for ``pr``'s record type."""
    return ALLOCATORS[tuple(pr._fields)](T0, dr0, ds0, x, n_prev, dr_prev, ds_prev, dt, md, pr)


@overload(allocate)
def _allocate_overload(
    T0: Any, dr0: Any, ds0: Any, x: Any, n_prev: Any, dr_prev: Any, ds_prev: Any, dt: Any, md: Any, pr: Any
) -> Any:
    if not isinstance(pr, types.BaseNamedTuple):
        return None
    fn = ALLOCATORS.get(tuple(pr.instance_class._fields))  # type: ignore[attr-defined]
    if fn is None:
        return None

    def impl(
        T0: Any, dr0: Any, ds0: Any, x: Any, n_prev: Any, dr_prev: Any, ds_prev: Any, dt: Any, md: Any, pr: Any
    ) -> Any:
        return fn(T0, dr0, ds0, x, n_prev, dr_prev, ds_prev, dt, md, pr)

    return impl

"""``auvtrack simulate`` / ``reproduce`` on a vehicle flown with its own full plant (the REMUS 100 today):
:func:`run_plant_vehicle` in the reproduce layout.

:func:`auvtrack.analysis.remus_runs.run_plant_vehicle` flies the law (plant ``design``: model (6) with the
design coefficients; ``full``: the full plant registered for the vehicle's family).  This module views a result
whose inputs are not model (6)'s in the paper's input layout ``[T, delta_r, delta_s, delta_b]`` and builds the
time series and the summary with the helpers of :func:`auvtrack.analysis.reproduction.run_section_iv` (one
definition of each key).  On a full plant with a shaft, ``T`` is the propeller thrust of the shaft speed sent
(the plant adapter's ``shaft_thrust``), a fin the plant has not (``delta_b``) is 0.  ``constrained`` adds
``max_abs_shaft_cmd_rpm`` and ``max_abs_fin_cmd_deg`` (the largest commands sent to the plant, after the law's
own limits).  Pure (no I/O).
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from ..control import ParameterError, load_gains
from ..errors import ConfigError
from .remus_runs import plant_scale, plant_vehicle_controller, run_plant_vehicle
from .reproduction import _summary, _timeseries

__all__ = ["plant_vehicle_section_iv", "remus_section_iv"]


def plant_vehicle_section_iv(
    controller_name: str,
    plant: str,
    reference: Any,
    *,
    design_vehicle: Any,
    design_environment: Any,
    plant_vehicle: Any,
    duration: float,
    dt: float,
    initial_error_vector: np.ndarray | None = None,
    parameter_error: ParameterError | None = None,
    current: np.ndarray | None = None,
    current_record: dict[str, Any] | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(timeseries, summary) of one run, keys and columns as ``run_section_iv``'s.

    ``initial_error_vector`` None: the vehicle-scaled Sec. IV error (``remus_runs.section_iv_scaled_error``);
    ``current``: the plant's (n+1, 3) NED grid current or None; ``current_record``: stored as
    ``summary["current"]`` when given.
    """
    perr = parameter_error or ParameterError()
    ctrl = plant_vehicle_controller(
        controller_name, design_vehicle, design_environment, plant_vehicle, parameter_error=perr
    )
    wall = time.perf_counter()
    res, run = run_plant_vehicle(
        controller_name,
        plant,
        reference,
        design_vehicle=design_vehicle,
        design_environment=design_environment,
        plant_vehicle=plant_vehicle,
        duration=duration,
        dt=dt,
        controller=ctrl,
        initial_error_vector=initial_error_vector,
        current=current,
    )
    wall = time.perf_counter() - wall
    view = _paper_layout(res, plant_vehicle)
    ts = _timeseries(view)
    e0 = np.asarray(run["initial_error"], dtype=float)
    gains = getattr(ctrl, "gains", None) or load_gains()
    fin = plant_scale(plant_vehicle)[1]
    setup = (
        controller_name,
        plant,
        reference,
        "consistent",
        duration,
        dt,
        fin,
        e0,
        perr,
        design_environment,
        gains,
        wall,
    )
    summary = _summary(view, ts, setup, with_claims=False)
    if controller_name == "constrained":
        summary["lyapunov"]["equation"] = "none: the constrained law has no V3"
        summary.update(
            max_abs_shaft_cmd_rpm=run["max_abs_shaft_cmd_rpm"],
            max_abs_fin_cmd_deg=run["max_abs_fin_cmd_deg"],
        )
    if current_record is not None:
        summary["current"] = current_record
    return ts, summary


def _paper_layout(res: Any, plant_vehicle: Any) -> Any:
    """The result with ``u``, ``u_cmd`` as ``[T, delta_r, delta_s, delta_b]`` and the plant's water (unchanged when
    its inputs are model (6)'s already).

    ``T`` is the propeller thrust of the shaft speed ``n_rpm`` (the commanded one for ``u_cmd``) at the vehicle's
    speed (``shaft_thrust`` of the plant's adapter); an input the plant has not is 0."""
    from ..models.paper import INPUT_LABELS
    from ._design_plants import plant_adapter

    labels = tuple(res.input_labels)
    if labels == INPUT_LABELS:
        return res
    if "n_rpm" not in labels:
        raise ConfigError(f"no paper-layout view of inputs {labels} (a shaft speed n_rpm is needed for T)")
    adapter = plant_adapter(plant_vehicle, None)
    speed = np.linalg.norm(np.asarray(res.x)[:, 0:3], axis=1)

    def layout(u: np.ndarray) -> np.ndarray:
        thrust = adapter.shaft_thrust(u[:, labels.index("n_rpm")], speed)
        rest = [u[:, labels.index(n)] if n in labels else np.zeros(len(u)) for n in INPUT_LABELS[1:]]
        return np.column_stack([thrust, *rest])

    water = dict(
        density_kg_m3=float(adapter.environment.density_kg_m3), environment=f"{plant_vehicle.name} [environment]"
    )
    return dataclasses.replace(
        res,
        u=layout(np.asarray(res.u)),
        u_cmd=layout(np.asarray(res.u_cmd)),
        input_labels=INPUT_LABELS,
        metadata={**res.metadata, **water},
    )


remus_section_iv = plant_vehicle_section_iv  # session-4 name

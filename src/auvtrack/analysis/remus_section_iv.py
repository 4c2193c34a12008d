"""``auvtrack simulate`` on a REMUS 100 (family ``fossen-matrix``): :func:`run_remus` in the reproduce layout.

:func:`auvtrack.analysis.remus_runs.run_remus` flies the law (plant ``design``: model (6) with the
design coefficients; ``full``: the MSS REMUS 100).  This module views its result in the paper's
input layout ``[T, delta_r, delta_s, delta_b]`` and builds the time series and the summary with the
helpers of :func:`auvtrack.analysis.reproduction.run_section_iv` (one definition of each key).  On the
full plant ``T`` is the propeller thrust ``X_prop`` of the shaft speed sent (``models.remus100``), ``delta_b``
is 0 (no bow planes).  ``constrained`` adds ``max_abs_shaft_cmd_rpm`` and ``max_abs_fin_cmd_deg`` (the
largest commands sent to the plant, after the law's own limits).  Pure (no I/O).
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from ..control import ParameterError, load_gains
from .remus_runs import remus_controller, run_remus
from .reproduction import _summary, _timeseries

__all__ = ["remus_section_iv"]


def remus_section_iv(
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
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(timeseries, summary) of one REMUS run, keys and columns as ``run_section_iv``'s.

    ``initial_error_vector`` None: the vehicle-scaled Sec. IV error (``remus_runs.section_iv_scaled_error``).
    """
    perr = parameter_error or ParameterError()
    ctrl = remus_controller(controller_name, design_vehicle, design_environment, plant_vehicle, parameter_error=perr)
    wall = time.perf_counter()
    res, run = run_remus(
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
    )
    wall = time.perf_counter() - wall
    view = _paper_layout(res, plant_vehicle) if plant == "full" else res
    ts = _timeseries(view)
    e0 = np.asarray(run["initial_error"], dtype=float)
    gains = getattr(ctrl, "gains", None) or load_gains()
    fin = float(plant_vehicle.max_fin_rad)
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
    return ts, summary


def _paper_layout(res: Any, plant_vehicle: Any) -> Any:
    """The full-plant result with ``u``, ``u_cmd`` as ``[T, delta_r, delta_s, delta_b]`` and the plant's water.

    ``T`` is the propeller thrust of the shaft speed (the commanded one for ``u_cmd``) at the vehicle's speed."""
    from ..models.paper import INPUT_LABELS
    from ..models.remus100 import remus100_params, remus100_propeller

    p = remus100_params(plant_vehicle)
    speed = np.linalg.norm(np.asarray(res.x)[:, 0:3], axis=1)

    def layout(u: np.ndarray) -> np.ndarray:
        thrust = [remus100_propeller(n / 60.0, U, p)[0] if np.isfinite(n) else np.nan for n, U in zip(u[:, 2], speed)]
        return np.column_stack([thrust, u[:, 0], u[:, 1], np.zeros(len(u))])

    water = dict(density_kg_m3=float(plant_vehicle.rho), environment=f"{plant_vehicle.name} [environment]")
    return dataclasses.replace(
        res,
        u=layout(np.asarray(res.u)),
        u_cmd=layout(np.asarray(res.u_cmd)),
        input_labels=INPUT_LABELS,
        metadata={**res.metadata, **water},
    )

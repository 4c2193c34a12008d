"""Seeded sampling: each run's draws are a pure function of (master seed, run index).

``run_seed(master, i)`` is the first 63 bits of ``SeedSequence(master, spawn_key=(i,))``, the
i-th child of ``SeedSequence(master).spawn(n)`` for any n > i.  The run's draws come from four
independent streams ``SeedSequence(run_seed, spawn_key=(k,))`` -- k = 0 parameter errors,
1 initial errors, 2 current (speed and direction), 3 trajectory, 4 the Gauss-Markov current's
noise (``current_grid``) -- so changing one distribution does not shift the
others, and a run can be recreated from its ``seed`` column alone (with the same spec).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._spec import CampaignSpec

__all__ = [
    "run_seed",
    "RunSample",
    "sample_run",
    "reference_grid",
    "current_grid",
    "STREAM_PARAMETERS",
    "STREAM_INITIAL",
    "STREAM_CURRENT",
    "STREAM_TRAJECTORY",
]

STREAM_PARAMETERS, STREAM_INITIAL, STREAM_CURRENT, STREAM_TRAJECTORY, STREAM_CURRENT_NOISE = 0, 1, 2, 3, 4


def run_seed(master_seed: int, index: int) -> int:
    """63-bit seed of run ``index`` (a non-negative int that fits int64 columns)."""
    ss = np.random.SeedSequence(int(master_seed), spawn_key=(int(index),))
    return int(ss.generate_state(1, np.uint64)[0] >> np.uint64(1))


def _rng(seed: int, stream: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(stream,))))


@dataclass(frozen=True, slots=True, kw_only=True)
class RunSample:
    """Everything random about one run.

    Attributes
    ----------
    index, seed : int
    parameter_fraction : float         size of the hydrodynamic-parameter error (0.1 = 10 %)
    hydro_factors : (n_coeff,) array   controller coefficient = plant coefficient * factor
    rigid_factors : (4,) array         mass, Ix, Iy, Iz factors of the controller's model
    initial_error : (12,) array        x0 - x_R(0) in STATE_LABELS order [SI, rad]
    current_ned_m_s : (3,) array       plant current (horizontal)
    trajectory_index : int             which of the planned references (reference_grid order)
    """

    index: int
    seed: int
    parameter_fraction: float
    hydro_factors: np.ndarray
    rigid_factors: np.ndarray
    initial_error: np.ndarray
    current_ned_m_s: np.ndarray
    trajectory_index: int

    @property
    def parameter_error_rms(self) -> float:
        """RMS relative error of the controller's hydrodynamic coefficients."""
        return float(np.sqrt(np.mean((self.hydro_factors - 1.0) ** 2)))


def _factors(rng, n: int, fraction: float, signs: str) -> np.ndarray:
    draws = rng.random(n)  # always n draws, whatever the mode
    if signs == "plus":
        return np.full(n, 1.0 + fraction)
    if signs == "minus":
        return np.full(n, 1.0 - fraction)
    if signs == "random":
        return 1.0 + fraction * np.where(draws < 0.5, -1.0, 1.0)
    return 1.0 + fraction * (2.0 * draws - 1.0)  # uniform in [1 - f, 1 + f]


def reference_grid(spec: CampaignSpec) -> list[dict[str, float]]:
    """Curve-parameter overrides of every distinct reference (mixed radix over the choices)."""
    combos: list[dict[str, float]] = [{}]
    for key, d in spec.trajectory_parameters:
        combos = [dict(c, **{key: v}) for c in combos for v in d.values]
    return combos


def sample_run(spec: CampaignSpec, index: int, n_coefficients: int) -> RunSample:
    """The draws of run ``index`` (a pure function of ``spec`` and ``index``)."""
    if not (0 <= index < spec.runs):
        raise IndexError(f"run index {index} outside [0, {spec.runs})")
    seed = run_seed(spec.master_seed, index)
    rp = _rng(seed, STREAM_PARAMETERS)
    frac = spec.parameter_fraction.draw(rp)
    hydro = _factors(rp, n_coefficients, frac, spec.parameter_signs)
    rigid = _factors(rp, 4, spec.rigid_body_fraction, spec.parameter_signs)
    ri = _rng(seed, STREAM_INITIAL)
    scale = spec.initial_scale.draw(ri)
    mag = np.zeros(12)
    mag[0:3] = spec.initial_linear_velocity_m_s
    mag[3:6] = spec.initial_angular_velocity_rad_s
    mag[6:9] = spec.initial_position_m
    mag[9:12] = np.radians(spec.initial_euler_deg)
    sdraw = ri.random(12)
    if spec.initial_signs == "plus":
        sign = np.ones(12)
    elif spec.initial_signs == "minus":
        sign = -np.ones(12)
    else:
        sign = np.where(sdraw < 0.5, -1.0, 1.0)
    err = scale * sign * mag
    rc = _rng(seed, STREAM_CURRENT)
    speed = spec.current_speed_m_s.draw(rc)
    direction = math.radians(spec.current_direction_deg.draw(rc))
    cur = np.array([speed * math.cos(direction), speed * math.sin(direction), 0.0])
    rt = _rng(seed, STREAM_TRAJECTORY)
    tidx = 0
    for _, d in spec.trajectory_parameters:
        x = rt.random()
        k = min(int(x * len(d.values)), len(d.values) - 1)
        tidx = tidx * len(d.values) + k
    for a in (hydro, rigid, err, cur):
        a.flags.writeable = False
    return RunSample(
        index=int(index),
        seed=seed,
        parameter_fraction=float(frac),
        hydro_factors=hydro,
        rigid_factors=rigid,
        initial_error=err,
        current_ned_m_s=cur,
        trajectory_index=tidx,
    )


def current_grid(spec: CampaignSpec, sample: RunSample) -> np.ndarray:
    """The plant's NED current of run ``sample`` on the simulation grid (``auvtrack.models.currents``):
    one row (3,) for ``model = "constant"``; for ``"gauss-markov"`` (n_steps + 1, 3), started at the
    run's sampled speed and direction (the process means), speed bounded to the spec's
    ``[speed_min_m_s, speed_max_m_s]`` (default: the ``speed_m_s`` range),
    noise from the run's stream ``STREAM_CURRENT_NOISE``."""
    from ..models.currents import GaussMarkovCurrent

    if spec.current_model == "constant":
        return np.asarray(sample.current_ned_m_s, dtype=np.float64).reshape(1, 3)
    speed = float(np.hypot(sample.current_ned_m_s[0], sample.current_ned_m_s[1]))
    lo, hi = spec.current_speed_bounds_m_s or (spec.current_speed_m_s.lo, spec.current_speed_m_s.hi)
    gm = GaussMarkovCurrent(
        speed_m_s=speed,
        direction_deg=math.degrees(math.atan2(sample.current_ned_m_s[1], sample.current_ned_m_s[0])),
        speed_time_constant_s=spec.current_time_constants_s[0],
        direction_time_constant_s=spec.current_time_constants_s[1],
        speed_noise=spec.current_noise[0],
        direction_noise_deg=spec.current_noise[1],
        speed_min_m_s=min(lo, speed),
        speed_max_m_s=max(hi, speed),
    )
    return gm.sample(spec.n_steps, spec.dt_s, _rng(sample.seed, STREAM_CURRENT_NOISE))

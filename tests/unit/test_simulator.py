"""Simulator: RK4 convergence order against scipy, numba == numpy, batch == singles, statuses, bad input."""

import math

import numpy as np
import pytest

from auvtrack.errors import ConfigError, SimulationError
from auvtrack.models import PaperModel
from auvtrack.models.paper import PaperParams, paper_params_array
from auvtrack.simulation import Actuators, Output, Status, integrate_adaptive, simulate
from auvtrack.simulation._kernels.paper import open_loop_paper, open_loop_paper_batch

X0 = np.array([1.0, 0.1, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, -0.1, 0.0])
TAU = np.array([600.0, 0.3, 0.2, -0.2])  # a turning, diving, rolling manoeuvre


def test_rk4_convergence_order_is_four():
    """Halving dt divides the RK4 error by ~16 (reference: DOP853 at rtol = atol = 1e-13)."""
    sol = integrate_adaptive(X0, duration=20.0, inputs=lambda t: TAU, t_eval=[20.0], rtol=1e-13, atol=1e-13)
    errors = []
    for dt in (0.4, 0.2, 0.1, 0.05):
        r = simulate(X0, duration=20.0, dt=dt, inputs=TAU)
        errors.append(np.max(np.abs(r.x[-1] - sol.y[:, -1])))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    order = np.log2(ratios)
    assert np.all((order > 3.8) & (order < 4.3)), order


def test_numba_and_numpy_agree_over_1000_steps():
    rng = np.random.default_rng(7)
    t = np.arange(1000) * 0.01
    inputs = np.column_stack(
        [500 + 100 * np.sin(t), 0.2 * np.cos(0.5 * t), 0.1 * np.sin(0.3 * t), -0.1 * np.sin(0.3 * t)]
    )
    x0 = X0 + rng.normal(scale=0.01, size=12)
    a = simulate(x0, duration=10.0, dt=0.01, inputs=inputs, backend="numba")
    b = simulate(x0, duration=10.0, dt=0.01, inputs=inputs, backend="numpy")
    scale = np.maximum(1.0, np.abs(b.x))
    assert np.max(np.abs(a.x - b.x) / scale) < 1e-12


def test_batch_of_n_equals_n_single_runs():
    rng = np.random.default_rng(3)
    B, n = 16, 500
    P0 = PaperModel().params
    x0 = np.tile(X0, (B, 1)) + rng.normal(scale=0.02, size=(B, 12))
    tau = np.tile(TAU, (B, 1)) * rng.uniform(0.5, 1.5, size=(B, 4))
    P = paper_params_array([PaperParams(*(np.array(P0) * f)) for f in rng.uniform(0.95, 1.05, size=(B, len(P0)))])
    final = np.empty((B, 12))
    steps = np.empty(B, np.int64)
    open_loop_paper_batch(x0, tau, P, 0.01, n, final, steps)
    for b in range(B):
        out = np.empty((n + 1, 12))
        assert open_loop_paper(x0[b], np.tile(tau[b], (n, 1)), P[b], 0.01, n, out) == n
        np.testing.assert_array_equal(out[-1], final[b])
    assert np.all(steps == n)


def test_fin_saturation_is_applied_in_open_loop():
    r = simulate(
        X0, duration=1.0, dt=0.1, inputs=[0.0, 1.0, -1.0, 0.0], actuators=Actuators(fin_limit_rad=math.radians(30))
    )
    assert np.allclose(r.signal("delta_r"), math.radians(30)) and np.allclose(r.signal("delta_s"), -math.radians(30))


def test_fin_rate_limit():
    r = simulate(X0, duration=1.0, dt=0.1, inputs=[0.0, 0.5, 0.0, 0.0], actuators=Actuators(fin_rate_limit_rad_s=0.1))
    d = np.diff(r.signal("delta_r")[:-1])
    assert np.all(d <= 0.1 * 0.1 + 1e-15)


def test_non_finite_run_stops_and_says_so():
    # an absurd thrust drives the state to overflow; the result must end at the last finite row
    with pytest.raises(SimulationError, match="non-finite") as info:
        simulate(X0, duration=50.0, dt=0.5, inputs=[1e308, 0.0, 0.0, 0.0])
    res = info.value.partial_result
    assert res.status is Status.NONFINITE and not res.ok
    assert np.all(np.isfinite(res.x))
    r = simulate(X0, duration=50.0, dt=0.5, inputs=[1e308, 0.0, 0.0, 0.0], output=Output(raise_on_failure=False))
    assert r.status is Status.NONFINITE and r.message


@pytest.mark.parametrize(
    "bad,pattern",
    [
        (dict(initial_state=np.r_[np.nan, X0[1:]]), "non-finite u"),
        (dict(initial_state=np.r_[X0[:10], math.radians(89.9), 0.0]), r"theta = 89\.900 deg"),
        (dict(duration=-1.0), "duration"),
        (dict(dt=0.0), "dt must be"),
        (dict(duration=1.005, dt=0.01), "whole number of steps"),
        (dict(inputs=[1.0, 2.0]), "inputs must be"),
        (dict(backend="fortran"), "backend"),
        (dict(plant="ship"), "unknown plant"),
    ],
)
def test_bad_input_gives_typed_actionable_errors(bad, pattern):
    kw = dict(initial_state=X0, duration=1.0, dt=0.01, inputs=TAU)
    kw.update(bad)
    x0 = kw.pop("initial_state")
    with pytest.raises(ConfigError, match=pattern):
        simulate(x0, **kw)


def test_result_labels_and_dataframe():
    r = simulate(X0, duration=1.0, dt=0.1, inputs=TAU)
    assert r.ok and r.message == ""
    df = r.to_dataframe()
    assert list(df.columns[:4]) == ["t", "x", "y", "z"] and len(df) == 11  # the time series file order
    np.testing.assert_array_equal(r.signal("theta"), r.x[:, 10])
    with pytest.raises(KeyError, match="available"):
        r.signal("nope")


def test_vehicle_at_rest_in_the_water_drifts_with_the_current():
    """Relative-velocity hydrodynamics: nu = R^T V_c, no rotation, no inputs -> no force; eta1_dot = V_c."""
    from auvtrack.models.kinematics import J1
    from auvtrack.vehicles import load_environment

    env = load_environment("paper", current_ned_m_s=[0.3, -0.2, 0.05])
    m = PaperModel(environment=env)
    x = np.zeros(12)
    x[11] = 0.7
    x[:3] = J1(x[9:12]).T @ env.current_ned_m_s
    xdot = m.dynamics(0.0, x, np.zeros(4))
    np.testing.assert_allclose(xdot[:6], 0.0, atol=1e-15)
    np.testing.assert_allclose(xdot[6:9], env.current_ned_m_s, atol=1e-15)
    # the same body velocity in still water is not force-free
    assert np.max(np.abs(PaperModel().dynamics(0.0, x, np.zeros(4))[:6])) > 1e-3


def test_current_enters_the_compiled_kernel_like_the_numpy_twin():
    from auvtrack.vehicles import load_environment

    env = load_environment("paper", current_ned_m_s=[0.3, -0.2, 0.05])
    a = simulate(X0, duration=10.0, dt=0.01, inputs=TAU, environment=env)
    b = simulate(X0, duration=10.0, dt=0.01, inputs=TAU, environment=env, backend="numpy")
    c = simulate(X0, duration=10.0, dt=0.01, inputs=TAU)
    assert np.max(np.abs(a.x - b.x) / np.maximum(1.0, np.abs(b.x))) < 1e-12
    assert np.max(np.abs(a.x[-1, 6:9] - c.x[-1, 6:9])) > 0.3  # the current moves the vehicle

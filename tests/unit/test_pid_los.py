"""PID/LOS baseline: numba kernel == numpy twin (1e-12), dispatch through the loop kernel, and it
actually tracks (straight-line trim reference, built here so the test does not need the planner)."""

import math

import numpy as np
import pytest

from auvtrack.control.kernels import pid_los_kernel as pid_los_control
from auvtrack.control.pid_los import (
    PidLosController,
    PidLosGains,
    load_pid_los_gains,
    pid_los_gains_record,
    pid_los_law,
)
from auvtrack.control.pid_los_law import N_PID_STATES, PID_GAIN_LABELS, PidLosGainsRecord
from auvtrack.errors import ConfigError
from auvtrack.models import PaperModel, paper_rhs
from auvtrack.simulation import simulate

U0, PSI0 = 1.5, 0.3


class LineReference:
    """Exact straight-line trim of model (6): level, u = 1.5 m/s, psi = 0.3 rad (see test_closed_loop_sim)."""

    def __init__(self, duration, dt=0.01):
        self.t = np.arange(int(round(duration / dt)) + 1) * dt
        s0 = np.zeros(12)
        s0[0] = U0
        s0[11] = PSI0
        sd = paper_rhs(0.0, s0, np.zeros(4), PaperModel().params)
        sd[:6] = 0.0
        self.state = np.tile(s0, (len(self.t), 1))
        self.state[:, 6:9] += self.t[:, None] * sd[6:9]
        self.state_dot = np.tile(sd, (len(self.t), 1))

    def at(self, t):
        raise AssertionError("sampled on the grid")


def _random_case(rng):
    ref = np.zeros(12)
    ref[0] = 1.4
    ref[10] = rng.uniform(-0.3, 0.3)
    ref[11] = rng.uniform(-3, 3)
    ref[6:9] = rng.normal(size=3) * 50
    ref_dot = rng.normal(size=12) * 0.05
    ref_dot[6:9] = [1.2, 0.6, 0.3] * rng.uniform(0.5, 1.5, 3)
    x = ref + rng.normal(size=12) * [0.1, 0.02, 0.01, 0.01, 0.01, 0.01, 3, 3, 2, 0.05, 0.1, 0.5]
    cstate = rng.normal(size=N_PID_STATES)
    return x, ref, ref_dot, cstate


def test_kernel_matches_numpy_twin_to_1e_12():
    rng = np.random.default_rng(5)
    c = PidLosController()
    for _ in range(200):
        x, ref, ref_dot, cs = _random_case(rng)
        tau_np, cs_np = pid_los_law(x, ref, ref_dot, c.cparams, c.gains_record, cs, 0.01)
        cs_nb = cs.copy()
        tau_nb = np.empty(4)
        v3 = pid_los_control(x, ref, ref_dot, c.cparams, c.gains_record, cs_nb, 0.01, tau_nb)
        assert math.isnan(v3)
        np.testing.assert_allclose(tau_nb, tau_np, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(cs_nb, cs_np, rtol=1e-12, atol=1e-15)
        assert not np.array_equal(cs_nb, cs)  # the integrators moved, in place
        assert tau_nb[3] == -tau_nb[2]


def test_controller_object_and_kernel_arguments():
    c = PidLosController()
    cs0, cparams, gains, variant = c.kernel_arguments()
    assert variant == 0
    assert cs0.shape == (N_PID_STATES,) and not cs0.any() and isinstance(gains, PidLosGainsRecord)
    x, ref, ref_dot, cs = _random_case(np.random.default_rng(1))
    a, sa = c.control(0.0, x, ref, ref_dot, cs, dt=0.01)
    b, sb = c.control(0.0, x, ref, ref_dot, cs, dt=0.01, backend="numpy")
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sa, sb, rtol=1e-12, atol=1e-15)


def _numpy_closed_loop(x0, ref, c, n, dt, fin_limit):
    """Pure-numpy closed loop (same order as _kernels.loop._closed_loop_core, no rate limit)."""
    P = PaperModel().params
    x = x0.copy()
    cs = c.initial_state()
    X = [x.copy()]
    for k in range(n):
        cmd, cs = pid_los_law(x, ref.state[k], ref.state_dot[k], c.cparams, c.gains_record, cs, dt)
        tau = cmd.copy()
        tau[1:] = np.clip(cmd[1:], -fin_limit, fin_limit)
        f = lambda s: paper_rhs(0.0, s, tau, P)
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        X.append(x.copy())
    return np.array(X)


def test_compiled_closed_loop_matches_numpy_loop():
    ref = LineReference(5.0)
    x0 = ref.state[0].copy()
    x0[6:9] += [1.0, -2.0, 0.5]
    x0[11] += 0.1
    x0[0] += 0.1
    c = PidLosController()
    r = simulate(x0, duration=5.0, controller=c, reference=ref)
    X = _numpy_closed_loop(x0, ref, c, 500, 0.01, math.radians(30.0))
    assert np.max(np.abs(r.x - X) / np.maximum(1.0, np.abs(X))) < 1e-12


def test_tracks_a_line_from_a_large_offset_and_compensates_model_errors():
    """5 m cross-track, 3 m depth and 10 deg heading errors, controller model with +10 % errors."""
    from auvtrack.control import ParameterError, perturb_vehicle

    ref = LineReference(200.0)
    x0 = ref.state[0].copy()
    x0[6:9] += [0.0, 5.0, 3.0]
    x0[11] += math.radians(10.0)
    c = PidLosController(vehicle=perturb_vehicle(PaperModel().vehicle, ParameterError()))
    r = simulate(x0, duration=200.0, controller=c, reference=ref)
    e = np.linalg.norm(r.x[:, 6:9] - r.reference[:, 6:9], axis=1)
    assert e[0] > 5.0
    assert e[-1] < 0.05, e[-1]  # converged (integral action)
    assert np.max(e[len(e) // 2 :]) < 0.5  # and stays there
    assert abs(r.x[-1, 11] - PSI0) < math.radians(0.5)


def test_gains_file_is_strict(tmp_path):
    g = load_pid_los_gains()
    assert g.lookahead_horizontal_m == 15.0 and "Fossen" in g.source
    assert pid_los_gains_record(g)._fields == PID_GAIN_LABELS
    text = tmp_path / "g.toml"
    from importlib import resources

    base = resources.files("auvtrack.control.data").joinpath("pid_los_gains.toml").read_text()
    text.write_text(base.replace("zeta = 0.9", "zeta = 0.9\nzetta = 1.0", 1))
    with pytest.raises(ConfigError, match="unknown key 'zetta'"):
        load_pid_los_gains(text)
    text.write_text(base.replace("lookahead_horizontal_m = 15.0", "lookahead_horizontal_m = -1.0"))
    with pytest.raises(ConfigError, match="lookahead_horizontal_m"):
        load_pid_los_gains(text)
    with pytest.raises(ConfigError, match="omega_heading_rad_s"):
        PidLosGains(omega_heading_rad_s=0.0)

"""Closed-loop simulator paths: compiled loop == numpy twin, batch == singles, run statuses.

The reference here is the exact straight-line trim of model (6) (level, psi = 0.3 rad, u = 1.5 m/s:
every equation of (6) holds with v = w = p = q = r = 0 and T = -r2 Xuu u^2), so the tests do not
depend on the planner."""

import math
from dataclasses import dataclass

import numpy as np
import pytest

from auvtrack.control.backstepping import BacksteppingController
from auvtrack.errors import ConfigError
from auvtrack.models import PaperModel, paper_rhs
from auvtrack.simulation import Guards, Output, Status, simulate, simulate_batch

U0, PSI0 = 1.5, 0.3


@dataclass
class LineReference:
    t: np.ndarray
    state: np.ndarray
    state_dot: np.ndarray

    def at(self, t):
        s = self.state[0].copy()
        s[6:9] += t * self.state_dot[0, 6:9]
        return s, self.state_dot[0], np.zeros(4)


def line_reference(duration, dt=0.01):
    t = np.arange(int(round(duration / dt)) + 1) * dt
    s0 = np.zeros(12)
    s0[0] = U0
    s0[11] = PSI0
    sd = paper_rhs(0.0, s0, np.zeros(4), PaperModel().params)
    sd[:6] = 0.0  # trim: nu constant (u_dot is cancelled by T)
    state = np.tile(s0, (len(t), 1))
    state[:, 6:9] += t[:, None] * sd[6:9]
    return LineReference(t, state, np.tile(sd, (len(t), 1)))


def perturbed_start(ref):
    x0 = ref.state[0].copy()
    x0[6:9] += [0.3, 0.3, 0.2]
    x0[9:12] += math.radians(2.0)
    x0[0] += 0.1
    x0[1] += 0.01
    x0[2] += 1e-3
    return x0


@pytest.mark.parametrize("variant", ["printed", "corrected"])
def test_compiled_loop_matches_numpy_twin(variant):
    """1000 closed-loop steps; (longer horizons amplify round-off where a loop is unstable)."""
    ref = line_reference(10.0)
    c = BacksteppingController(variant=variant)
    x0 = perturbed_start(ref)
    a = simulate(x0, duration=10.0, controller=c, reference=ref, output=Output(raise_on_failure=False))
    b = simulate(x0, duration=10.0, controller=c, reference=ref, output=Output(raise_on_failure=False), backend="numpy")
    assert a.status == b.status and len(a.t) == len(b.t)
    assert np.max(np.abs(a.x - b.x) / np.maximum(1.0, np.abs(b.x))) < 1e-12
    np.testing.assert_allclose(a.u, b.u, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(a.lyapunov, b.lyapunov, rtol=1e-10)


def test_batch_of_n_equals_n_single_closed_loop_runs():
    ref = line_reference(30.0)
    rng = np.random.default_rng(11)
    B = 6
    X0 = np.tile(perturbed_start(ref), (B, 1))
    X0[:, 6:9] += rng.normal(scale=0.3, size=(B, 3))
    cs = [
        BacksteppingController(variant="printed", vehicle=PaperModel().vehicle.with_hydro(Yv=-0.1 * (1 + 0.05 * b)))
        for b in range(B)
    ]
    br = simulate_batch(
        X0, controllers=cs, references=[ref], duration=30.0, output=Output(raise_on_failure=False, save_every=5)
    )
    for b in range(B):
        r = simulate(X0[b], duration=30.0, controller=cs[b], reference=ref, output=Output(raise_on_failure=False))
        assert br.status[b] == r.status
        n = len(r.t[::5])
        np.testing.assert_array_equal(br.x[b, :n], r.x[::5])
        assert br.max_position_error_m[b] == r.stats["max_position_error_m"]
    one = br.run(0)
    assert one.x.shape[1] == 12 and one.t[1] == pytest.approx(0.05)


@pytest.mark.parametrize("variant", ["printed", "corrected"])
def test_zero_error_stays_on_an_exact_trim_reference(variant):
    """Exact model knowledge, zero initial error: only round-off drives the errors (10 s)."""
    ref = line_reference(10.0)
    c = BacksteppingController(variant=variant)
    r = simulate(ref.state[0], duration=10.0, controller=c, reference=ref)
    assert np.max(np.abs(r.errors())) < 1e-6


def test_divergence_threshold_gives_a_status_not_an_exception():
    ref = line_reference(20.0)
    x0 = perturbed_start(ref)
    r = simulate(
        x0,
        duration=20.0,
        controller=BacksteppingController(),
        reference=ref,
        guards=Guards(divergence_m=0.1),
        output=Output(raise_on_failure=False),
    )
    assert r.status is Status.DIVERGED and "exceeded 0.1 m" in r.message
    assert np.all(np.isfinite(r.x))


def test_closed_loop_rejects_zero_surge_start():
    ref = line_reference(5.0)
    x0 = ref.state[0].copy()
    x0[0] = 0.0
    with pytest.raises(ConfigError, match=r"u = 0 m/s .*divide by u\^2"):
        simulate(x0, duration=5.0, controller=BacksteppingController(), reference=ref)


def test_controller_without_reference_is_an_error():
    with pytest.raises(ConfigError, match="needs a reference"):
        simulate(np.r_[1.5, np.zeros(11)], duration=1.0, controller=BacksteppingController())

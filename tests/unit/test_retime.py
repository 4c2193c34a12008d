"""Retiming (``--retime``): the slowed plan fits the actuator envelope and is still an exact plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auvtrack.errors import ConfigError, PlanningError
from auvtrack.planning import (
    ConstantSpeed,
    SpeedProfile,
    StraightLine,
    TimedPath,
    builtin_scenario,
    plan,
)
from auvtrack.planning._retime import (
    ArcLengthSpeed,
    Envelope,
    RetimeOptions,
    demand_ratios,
    plan_scenario,
    retime,
)
from auvtrack.vehicles import load_vehicle

VEH = load_vehicle("nps-auv-ii-paper")
LINE = StraightLine(start_m=(0.0, 0.0, 0.0), direction=(1.0, 0.0, 0.0))


def _relaxed(duration: float, dt: float):
    def f(c):
        return plan(c, mode="consistent", duration=duration, dt=dt, vehicle=VEH, fin_limit_rad=math.pi / 2)

    return f


def _helix_relaxed(sc, duration: float):
    def f(c):
        return plan(
            c,
            mode="consistent",
            duration=duration,
            dt=0.05,
            vehicle=sc.vehicle,
            environment=sc.environment,
            fin_limit_rad=math.pi / 2,
        )

    return f


def test_arc_length_speed_derivatives_are_consistent():
    s = np.linspace(0.0, 100.0, 201)
    u = 1.0 + 0.5 * np.sin(s / 15.0) ** 2
    law = ArcLengthSpeed(s, u)
    t = np.linspace(0.5, law.duration_s - 0.5, 50)
    d = law.arc_length(t)
    h = 1e-3
    for k in range(3):
        fd = (law.arc_length(t + h)[k] - law.arc_length(t - h)[k]) / (2 * h)
        np.testing.assert_allclose(fd, d[k + 1], rtol=1e-6, atol=1e-8)
    # ds/dt = U(s) at the knots' interpolant, and t(s) = int ds / U (trapezoid on a fine grid)
    np.testing.assert_allclose(d[1], np.interp(d[0], s, u), rtol=2e-3)
    fine = np.linspace(0.0, 100.0, 20001)
    uf = 1.0 / law._w(fine)
    quad = np.sum(0.5 * (1 / uf[1:] + 1 / uf[:-1]) * np.diff(fine))
    assert law.duration_s == pytest.approx(quad, rel=1e-7)


def test_arc_length_speed_rejects_bad_profiles():
    with pytest.raises(ConfigError, match="> 0"):
        ArcLengthSpeed(np.linspace(0, 10, 10), np.r_[np.ones(9), 0.0])
    with pytest.raises(ConfigError, match="increase"):
        ArcLengthSpeed(np.r_[0.0, 2.0, 1.0, 3.0, 4.0, 5.0], np.ones(6))


def test_straight_line_thrust_limit_gives_the_steady_speed_of_6a():
    # On a straight line at steady speed (6a) gives T proportional to u^2, so the fastest speed within
    # margin' * limit is U sqrt(margin' * limit / T(U)), with margin' = 0.97 margin (module docstring).
    pf = _relaxed(20.0, 0.1)
    nominal = ConstantSpeed(speed_m_s=2.0)
    T2 = abs(pf(TimedPath(LINE, nominal)).feedforward[0, 0])
    env = Envelope(fin_limit_rad=math.radians(30), thrust_limit_N=0.5 * T2)
    ref, rep = retime(pf, LINE, env, timing=nominal)
    assert rep.iterations == 1
    expected = 2.0 * math.sqrt(0.97 * 0.9 * 0.5)
    np.testing.assert_allclose(ref.state[:, 0], expected, rtol=1e-9)
    assert rep.max_ratio_after["thrust"] <= 0.9
    assert max(ref.report.residuals.values()) <= 1e-8


def test_speed_ramp_is_slowed_only_where_needed():
    pf = _relaxed(90.0, 0.1)
    nominal = SpeedProfile(initial_speed_m_s=1.5, change_times_s=(30.0,), speeds_m_s=(2.5,), max_acceleration_m_s2=0.1)
    T2 = abs(pf(TimedPath(LINE, ConstantSpeed(speed_m_s=2.0))).feedforward[0, 0])
    env = Envelope(fin_limit_rad=math.radians(30), thrust_limit_N=T2)
    ref, rep = retime(pf, LINE, env, timing=nominal)
    assert rep.max_ratio_before["thrust"] > 1.0
    ratios = demand_ratios(ref, env)
    assert ratios["thrust"].max() <= 0.9
    assert max(ref.report.residuals.values()) <= 1e-8
    # never faster than the nominal law, and unchanged where the nominal plan had slack (the first 30 s)
    s_nom = nominal.arc_length(ref.t)
    prof = np.interp(s_nom[0], rep.speed_profile_s_m, rep.speed_profile_m_s)
    assert np.all(rep.speed_profile_m_s <= np.interp(rep.speed_profile_s_m, s_nom[0], s_nom[1]) + 1e-12)
    np.testing.assert_allclose(ref.state[ref.t <= 20.0, 0], 1.5, rtol=1e-6)
    assert np.all(prof > 0)


def test_helix_is_time_warped_within_the_thrust_limit():
    sc = builtin_scenario("paper-helix")
    pf = _helix_relaxed(sc, 60.0)
    T = abs(pf(sc.curve).feedforward[0, 0])
    env = Envelope(fin_limit_rad=math.radians(30), thrust_limit_N=0.8 * T)
    ref, rep = retime(pf, sc.curve, env)
    assert rep.profile_unit == "1 (time warp)"
    assert demand_ratios(ref, env)["thrust"].max() <= 0.9
    assert max(ref.report.residuals.values()) <= 1e-8
    # the helix trim thrust scales with speed^2: the warp rate is sqrt(0.97 * 0.9 * 0.8)
    assert float(np.min(rep.speed_profile_m_s)) == pytest.approx(math.sqrt(0.97 * 0.9 * 0.8), rel=1e-6)


def test_fitting_plan_is_returned_unchanged():
    pf = _relaxed(20.0, 0.1)
    nominal = ConstantSpeed(speed_m_s=1.5)
    env = Envelope(fin_limit_rad=math.radians(30), thrust_limit_N=1e4)
    ref, rep = retime(pf, LINE, env, timing=nominal)
    assert rep.iterations == 0 and rep.timing_law is None
    np.testing.assert_array_equal(ref.state, pf(TimedPath(LINE, nominal)).state)


def test_fin_angle_set_by_curvature_cannot_be_fixed_by_slowing():
    sc = builtin_scenario("paper-helix")
    pf = _helix_relaxed(sc, 20.0)
    rudder = abs(pf(sc.curve).feedforward[0, 1])
    env = Envelope(fin_limit_rad=0.5 * rudder)  # the steady turn's rudder barely changes with speed
    with pytest.raises(PlanningError, match="delta_r|retime"):
        retime(pf, sc.curve, env, options=RetimeOptions(max_iterations=6))


def test_options_are_checked():
    with pytest.raises(ConfigError, match="margin"):
        RetimeOptions(margin=1.5)
    with pytest.raises(ConfigError, match="acceleration"):
        RetimeOptions(acceleration_m_s2=0.0)
    with pytest.raises(ConfigError, match="max_iterations"):
        RetimeOptions(max_iterations=0)


def test_plan_scenario_reports_with_the_real_limits():
    sc = builtin_scenario("paper-helix")
    import dataclasses

    T = abs(sc.plan(duration=20.0).feedforward[0, 0])
    sc2 = dataclasses.replace(sc, thrust_limit_N=0.8 * T)
    with pytest.raises(PlanningError, match="thrust"):
        sc2.plan(duration=20.0)
    ref, rep = plan_scenario(sc2, duration=20.0)
    assert rep.iterations >= 1
    assert ref.report.thrust_limit_N == pytest.approx(0.8 * T)
    assert ref.report.max_abs_thrust_N <= 0.9 * 0.8 * T


LINE_TOML = """
[scenario]
name = "line-fast"
[curve]
kind = "line"
direction = [1.0, 0.0, 0.0]
[timing]
kind = "constant-speed"
speed_m_s = 2.5
[plan]
mode = "consistent"
duration_s = 20.0
dt_s = 0.1
thrust_limit_N = {limit}
"""


def _cli(argv, capsys):
    from auvtrack.presentation.cli import main

    with pytest.raises(SystemExit) as exc:
        main(argv)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_cli_plan_retime_json(tmp_path, capsys):
    import json

    T2 = abs(_relaxed(20.0, 0.1)(TimedPath(LINE, ConstantSpeed(speed_m_s=2.0))).feedforward[0, 0])
    scen = tmp_path / "line.toml"
    scen.write_text(LINE_TOML.format(limit=T2))
    out = tmp_path / "ref.csv"
    code, _, err = _cli(["plan", str(scen), "--out", str(out)], capsys)
    assert code == 2 and "--retime" in err and not out.exists()
    code, stdout, err = _cli(["plan", str(scen), "--out", str(out), "--retime", "--json"], capsys)
    assert code == 0, err
    payload = json.loads(stdout)
    rt = payload["retime"]
    assert rt["max_ratio_before"]["thrust"] > 1.0 >= 0.9 >= rt["max_ratio_after"]["thrust"]
    assert payload["report"]["max_abs_thrust_N"] <= 0.9 * T2
    # steady (6a): the fastest speed within 0.97 * 0.9 * T(2 m/s) on this line
    assert rt["min_speed"] == pytest.approx(2.0 * (0.97 * 0.9) ** 0.5, rel=1e-9)

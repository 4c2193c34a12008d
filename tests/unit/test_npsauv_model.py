"""Full NPS AUV II model (models.npsauv): data file, numpy/numba twins, bad input, physics checks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auvtrack.errors import ConfigError, ControlError
from auvtrack.models.npsauv import (
    FULL_INPUT_LABELS,
    FULL_STATE_LABELS,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_PROPELLER_DOMAIN,
    NpsAuvModel,
    npsauv_mass_matrix,
    npsauv_params,
    npsauv_rhs,
    paper_inputs_to_full_commands,
    shaft_speed_from_thrust,
)
from auvtrack.models.npsauv import npsauv_rhs_kernel as npsauv_rhs_into
from auvtrack.models.paper import STATE_LABELS
from auvtrack.vehicles import CrossFlow, load_environment, load_vehicle
from auvtrack.vehicles.coefficients import HYDRODYNAMIC_NAMES

MSS = load_vehicle("nps-auv-ii-mss")
ENV = load_environment("mss")

# Coefficients exactly as listed in MSS npsauv.m (commit 736a3d1);
# "db2" names without the "2", Xuu = -Cd0.
README_COEFFICIENTS = """
Xpp 7.0e-3 Xqq -1.5e-2 Xrr 4.0e-3 Xpr 7.5e-4 Xudot -7.6e-3 Xwq -2.0e-1 Xvp -3.0e-3 Xvr 2.0e-2
Xqds 2.5e-2 Xqdb -1.3e-3 Xrdr -1.0e-3 Xvv 5.3e-2 Xww 1.7e-1 Xvdr 1.7e-3 Xwds 4.6e-2 Xwdb 5.0e-3
Xdsds -1.0e-2 Xdrdr -1.0e-2 Xqdsn 2.0e-3 Xwdsn 3.5e-3 Xdsdsn -1.6e-3 Xuu -0.00385
Ypdot 1.2e-4 Yrdot 1.2e-3 Ypq 4.0e-3 Yqr -6.5e-3 Yvdot -5.5e-2 Yp 3.0e-3 Yr 3.0e-2 Yvq 2.4e-2
Ywp 2.3e-1 Ywr -1.9e-2 Yv -1.0e-1 Yvw 6.8e-2 Ydr 2.7e-2
Zqdot -6.8e-3 Zpp 1.3e-4 Zpr 6.7e-3 Zrr -7.4e-3 Zwdot -2.4e-1 Zq -1.4e-1 Zvp -4.8e-2 Zvr 4.5e-2
Zw -3.0e-1 Zvv -6.8e-2 Zds -7.3e-2 Zdb -1.3e-2 Zqn -2.9e-3 Zwn -5.1e-3 Zdsn -1.0e-2
Kpdot -1.0e-3 Krdot -3.4e-5 Kpq -6.9e-5 Kqr 1.7e-2 Kvdot 1.2e-4 Kp -1.1e-2 Kr -8.4e-4 Kvq -5.1e-3
Kwp -1.3e-4 Kwr 1.4e-2 Kv 3.1e-3 Kvw -1.9e-1 Kdb 0 Kpn -5.7e-4 Kprop 0
Mqdot -1.7e-2 Mpp 5.3e-5 Mpr 5.0e-3 Mrr 2.9e-3 Mwdot -6.8e-3 Muq -6.8e-2 Mvp 1.2e-3 Mvr 1.7e-2
Muw 1.0e-1 Mvv -2.6e-2 Mds -4.1e-2 Mdb 3.5e-3 Mqn -1.6e-3 Mwn -2.9e-3 Mdsn -5.2e-3
Npdot -3.4e-5 Nrdot -3.4e-3 Npq -2.1e-2 Nqr 2.7e-3 Nvdot 1.2e-3 Np -8.4e-4 Nr -1.6e-2 Nvq -1.0e-2
Nwp -1.7e-2 Nwr 7.4e-3 Nv -7.4e-3 Nvw -2.7e-2 Ndr -1.3e-2 Nprop 0
"""


def _readme_coefficients() -> dict[str, float]:
    tok = README_COEFFICIENTS.split()
    return {tok[i]: float(tok[i + 1]) for i in range(0, len(tok), 2)}


def _random_states(rng, n, *, u_lo=0.3, u_hi=3.0):
    """States and commands in (and a little beyond) the ranges of the reference file."""
    X = np.empty((n, 17))
    X[:, 0] = rng.uniform(u_lo, u_hi, n)
    X[:, 1:3] = rng.uniform(-0.5, 0.5, (n, 2))
    X[:, 3:6] = rng.uniform(-0.4, 0.4, (n, 3))
    X[:, 6:9] = rng.uniform(-100, 100, (n, 3))
    X[:, 9:11] = rng.uniform(-1.0, 1.0, (n, 2))
    X[:, 11] = rng.uniform(-math.pi, math.pi, n)
    X[:, 12:16] = rng.uniform(-0.5, 0.5, (n, 4))  # beyond the 20 deg limit: exercises the clip
    X[:, 16] = rng.uniform(0.0, 1800.0, n)  # beyond 1500 rpm
    U = np.empty((n, 5))
    U[:, :4] = rng.uniform(-0.4, 0.4, (n, 4))
    U[:, 4] = rng.uniform(-200.0, 1600.0, n)
    return X, U


# ----------------------------------------------------------------------------- data file
def test_labels():
    assert FULL_STATE_LABELS[:12] == STATE_LABELS
    assert FULL_STATE_LABELS[12:] == ("delta_r", "delta_s", "delta_bp", "delta_bs", "n_rpm")
    assert FULL_INPUT_LABELS == ("delta_r_cmd", "delta_s_cmd", "delta_bp_cmd", "delta_bs_cmd", "n_cmd_rpm")


def test_mss_data_file_constants():
    rb = MSS.rigid_body
    assert rb.mass_kg == pytest.approx(rb.weight_N / 9.81, rel=1e-15)  # npsauv.m: mass = W/g
    assert rb.mass_kg == pytest.approx(5443.4, abs=0.05)  # README: ~5443.4 kg
    assert (rb.length_m, rb.weight_N, rb.buoyancy_N) == (5.3, 53400.0, 53400.0)
    assert (rb.Ix_kg_m2, rb.Iy_kg_m2, rb.Iz_kg_m2) == (2038.0, 13587.0, 13587.0)
    assert (rb.Ixy_kg_m2, rb.Iyz_kg_m2, rb.Ixz_kg_m2) == (-13.58, -13.58, -13.58)
    np.testing.assert_array_equal(rb.inertia_matrix[0, 1:], [13.58, 13.58])  # inertia holds -Ixy
    np.testing.assert_array_equal(rb.r_g_m, [0.0, 0.0, 0.061])
    np.testing.assert_array_equal(rb.r_b_m, [0.0, 0.0, 0.0])
    assert MSS.default_environment == "mss" and ENV.density_kg_m3 == 1025.0
    assert MSS.actuators.fin_limit_rad == pytest.approx(math.radians(20.0), rel=1e-15)
    assert MSS.actuators.fin_time_constant_s == 0.1
    p, c = MSS.propulsion, MSS.crossflow
    assert (p.advance_coefficient, p.thrust_coefficient, p.max_speed_rpm, p.time_constant_s) == (
        0.012,
        0.008,
        1500.0,
        0.1,
    )
    assert (c.Cdy, c.Cdz, c.height_m, c.breadth_m, c.n_strips) == (0.5, 0.6, 0.53, 0.53, 10)


def test_mss_data_file_has_every_coefficient_with_the_readme_value():
    ref = _readme_coefficients()
    assert set(ref) == set(HYDRODYNAMIC_NAMES) == set(MSS.hydro)
    for name, value in ref.items():
        assert MSS.hydro[name] == value, name


def test_mass_matrix_structure():
    M = npsauv_mass_matrix(MSS, ENV)
    r3 = 0.5 * 1025.0 * 5.3**3
    m = 53400.0 / 9.81
    assert M[0, 0] == pytest.approx(m - r3 * -7.6e-3, rel=1e-14)
    assert M[4, 4] == pytest.approx(13587.0 - r3 * 5.3**2 * -1.7e-2, rel=1e-14)
    assert M[0, 4] == pytest.approx(m * 0.061, rel=1e-14)  # -m S(r_g): coupling surge-pitch
    assert M[1, 3] == pytest.approx(-m * 0.061 - r3 * 5.3 * 1.2e-4, rel=1e-14)
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-9)  # Ypdot = Kvdot etc.: symmetric here
    assert np.linalg.eigvalsh(M).min() > 0


# ----------------------------------------------------------------------------- twins
@pytest.mark.parametrize("variant", ["mss", "corrected"])
@pytest.mark.parametrize("current", [(0.0, 0.0, 0.0), (0.2, -0.15, 0.05)])
def test_numba_matches_numpy_on_random_states(variant, current):
    rng = np.random.default_rng(20240603)
    P = npsauv_params(MSS, load_environment("mss", current_ned_m_s=current), variant=variant)
    X, U = _random_states(rng, 300, u_lo=0.5)  # u_r > 0.2 m/s: inside the propeller domain
    out = np.empty(17)
    for x, u in zip(X, U):
        ref = npsauv_rhs(0.0, x, u, P)
        assert npsauv_rhs_into(x, u, P, out) == STATUS_OK
        np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(ref).max()))


def test_numba_matches_numpy_off_axis_centre_of_gravity():
    """x_G, y_G != 0 and r_B != 0 exercise the terms that the NPS AUV II data leave at zero."""
    rb = dataclasses.replace(MSS.rigid_body, r_g_m=[0.05, -0.02, 0.061], r_b_m=[0.01, 0.0, -0.01], buoyancy_N=53000.0)
    P = npsauv_params(dataclasses.replace(MSS, rigid_body=rb), ENV)
    rng = np.random.default_rng(7)
    X, U = _random_states(rng, 100)
    out = np.empty(17)
    for x, u in zip(X, U):
        ref = npsauv_rhs(0.0, x, u, P)
        assert npsauv_rhs_into(x, u, P, out) == STATUS_OK
        np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(ref).max()))


def test_params_are_read_only():
    P = npsauv_params()
    with pytest.raises(TypeError):
        P[0] = 1.0
    with pytest.raises(AttributeError):
        P.mass = 1.0


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("index", [0, 4, 10, 16])
def test_nan_state_is_a_config_error(index):
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 1000.0])
    x[index] = np.nan
    with pytest.raises(ConfigError, match=FULL_STATE_LABELS[index]):
        NpsAuvModel().dynamics(0.0, x, np.zeros(5))
    with pytest.raises(ConfigError, match="not finite"):
        npsauv_rhs(0.0, x, np.zeros(5), npsauv_params())
    out = np.empty(17)
    assert npsauv_rhs_into(x, np.zeros(5), npsauv_params(), out) == STATUS_NONFINITE


def test_inf_command_and_wrong_shape_are_config_errors():
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 1000.0])
    with pytest.raises(ConfigError, match="n_cmd_rpm"):
        NpsAuvModel().dynamics(0.0, x, [0, 0, 0, 0, np.inf])
    with pytest.raises(ConfigError, match=r"\(17,\)"):
        NpsAuvModel().dynamics(0.0, x[:12], np.zeros(5))


def test_reverse_thrust_outside_the_propeller_model_is_not_a_silent_nan():
    # n = -1500 rpm at u = 0.5 m/s: prop = 0.012 n/u = -3.77, Ct = 0.112 |prop| prop = -1.60 < -1
    x = np.array([0.5, 0, 0, 0, 0, 0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, -1500.0])
    with pytest.raises(ControlError, match=r"Ct = -1\.59"):
        NpsAuvModel().dynamics(0.0, x, np.zeros(5))
    out = np.zeros(17)
    assert npsauv_rhs_into(x, np.zeros(5), npsauv_params(), out) == STATUS_PROPELLER_DOMAIN
    assert np.all(np.isnan(out))
    # just inside the domain (Ct = -0.99) the model is finite, and eps is real
    n_ok = -math.sqrt(0.99 / (0.008 * 5.3**2 / 2)) * 0.5 / 0.012 * 60 / (2 * math.pi)
    x[16] = n_ok
    assert np.all(np.isfinite(NpsAuvModel().dynamics(0.0, x, np.zeros(5))))


def test_pack_rejects_unknown_variant_and_rate_limit():
    with pytest.raises(ConfigError, match="variant 'fossen'.*allowed: mss, corrected"):
        npsauv_params(variant="fossen")
    act = dataclasses.replace(MSS.actuators, fin_rate_limit_rad_s=0.5)
    with pytest.raises(ConfigError, match="rate limit"):
        npsauv_params(dataclasses.replace(MSS, actuators=act), ENV)
    with pytest.raises(ConfigError, match=r"\[propulsion\]"):
        npsauv_params(dataclasses.replace(MSS, propulsion=None), ENV)
    with pytest.raises(ConfigError, match="lacks coefficient"):
        npsauv_params(load_vehicle("nps-auv-ii-paper"), ENV)


# ----------------------------------------------------------------------------- actuators
def test_actuator_state_is_saturated_not_the_command():
    P = npsauv_params()
    base = np.array([1.5, 0.05, 0.02, 0.01, 0.02, 0.03, 0, 0, 10, 0.1, 0.05, 0.3, 0, 0, 0, 0, 1000.0])
    lim = math.radians(20.0)
    x_in, x_out = base.copy(), base.copy()
    x_in[12:16] = [lim, -lim, lim, -lim]
    x_out[12:16] = [0.6, -0.6, 0.9, -0.9]  # beyond the limit: acts like the limit
    x_in[16], x_out[16] = 1500.0, 2000.0
    ui = np.array([0.5, -0.5, 0.0, 0.0, 3000.0])  # commands beyond the limits are not clipped
    a, b = npsauv_rhs(0, x_in, ui, P), npsauv_rhs(0, x_out, ui, P)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(a[12:], (ui - x_in[12:]) / 0.1, rtol=1e-15)


# ----------------------------------------------------------------------------- physics
def _bare_vehicle(**rigid):
    """All hydrodynamic coefficients zero, no cross-flow: only the rigid body remains."""
    rb = dataclasses.replace(MSS.rigid_body, **rigid)
    cf = CrossFlow(Cdy=0.0, Cdz=0.0, height_m=0.53, breadth_m=0.53, n_strips=10)
    return dataclasses.replace(
        MSS.with_hydro(**{n: 0.0 for n in HYDRODYNAMIC_NAMES}).with_hydro(Xuu=-1e-300), rigid_body=rb, crossflow=cf
    )


def test_rigid_body_coriolis_does_no_work_only_in_the_corrected_variant():
    """nu^T M_RB nu_dot = 0 for a free rigid body (nu^T C_RB(nu) nu = 0, C_RB skew-symmetric; Fossen 2021, Ch. 3).

    CG off all axes, CB = CG (no restoring moment), W = B.  The corrected variant conserves
    kinetic energy; npsauv.m's heave and pitch signs make the rigid body gain or lose energy.
    """
    veh = _bare_vehicle(r_g_m=[0.04, -0.03, 0.061], r_b_m=[0.04, -0.03, 0.061])
    M = npsauv_mass_matrix(veh, ENV)
    rng = np.random.default_rng(1)
    X, U = _random_states(rng, 50)
    X[:, 16] = 0.0  # no propeller
    for variant, conserves in (("corrected", True), ("mss", False)):
        P = npsauv_params(veh, ENV, variant=variant)
        power = []
        for x in X:
            nu = x[:6]
            nud = npsauv_rhs(0.0, x, np.zeros(5), P)[:6]
            power.append((nu @ M @ nud, np.abs(nu) @ np.abs(M) @ np.abs(nud)))
        power = np.array(power)
        rel = np.abs(power[:, 0]) / power[:, 1]
        if conserves:
            assert rel.max() < 1e-12, variant
        else:
            assert np.median(rel) > 1e-3, variant


def _strip_forces(v, w, q, r, veh):
    """Independent strip-theory cross-flow: force per node and its moment about the origin."""
    L, cf = veh.rigid_body.length_m, veh.crossflow
    xs = -L / 2 + np.arange(cf.n_strips + 1) * (L / cf.n_strips)
    a, b = v + xs * r, w - xs * q
    U = np.hypot(a, b) + 1e-6
    d = cf.Cdy * cf.height_m * a**2 + cf.Cdz * cf.breadth_m * b**2
    Fy = -0.5 * ENV.density_kg_m3 * (L / cf.n_strips) * d * a / U
    Fz = -0.5 * ENV.density_kg_m3 * (L / cf.n_strips) * d * b / U
    # moment of a force F at (x, 0, 0): (0, -x Fz, x Fy)
    return np.array([Fy.sum(), Fz.sum(), -(xs * Fz).sum(), (xs * Fy).sum()])


@pytest.mark.parametrize("variant", ["mss", "corrected"])
def test_crossflow_against_strip_theory(variant):
    """Y, Z, N are the strip sums in both variants; M is their moment only when corrected.

    npsauv.m weights the pitch moment with (w + x q) where the strip heave force has (w - x q).
    """
    on = _bare_vehicle()
    off = dataclasses.replace(on, crossflow=CrossFlow(Cdy=0.0, Cdz=0.0, height_m=0.53, breadth_m=0.53, n_strips=10))
    on = dataclasses.replace(on, crossflow=MSS.crossflow)
    M = npsauv_mass_matrix(on, ENV)
    P_on, P_off = npsauv_params(on, ENV, variant=variant), npsauv_params(off, ENV, variant=variant)
    x = np.array([1.2, 0.2, 0.15, 0.0, 0.08, -0.05, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 0.0])
    tau_cf = M @ (npsauv_rhs(0, x, np.zeros(5), P_on) - npsauv_rhs(0, x, np.zeros(5), P_off))[:6]
    Fy, Fz, Mm, Nm = _strip_forces(0.2, 0.15, 0.08, -0.05, on)
    np.testing.assert_allclose(tau_cf[[1, 2, 5]], [Fy, Fz, Nm], rtol=1e-9)
    assert abs(tau_cf[0]) < 1e-9 and abs(tau_cf[3]) < 1e-9
    if variant == "corrected":
        assert tau_cf[4] == pytest.approx(Mm, rel=1e-9)
    else:
        assert abs(tau_cf[4] - Mm) > 0.1 * abs(Mm)
    assert P_on.s_cfm == (1.0 if variant == "mss" else -1.0)


def test_moving_with_the_current_feels_no_hydrodynamic_force():
    """nu = nu_c, omega = 0: the relative velocity is zero, so nu_dot is the at-rest value; eta_dot = V_c."""
    Vc = np.array([0.5, -0.3, 0.1])
    P_c = npsauv_params(MSS, load_environment("mss", current_ned_m_s=Vc))
    P_0 = npsauv_params(MSS, ENV)
    phi, theta, psi = 0.2, -0.1, 1.0
    from auvtrack.models.kinematics import J1

    nu_c = J1((phi, theta, psi)).T @ Vc
    x = np.array([*nu_c, 0, 0, 0, 5, 6, 7, phi, theta, psi, 0.1, 0.05, 0.02, 0.02, 800.0])
    x0 = x.copy()
    x0[:3] = 0.0
    ui = np.array([0.0, 0.0, 0.0, 0.0, 800.0])
    a, b = npsauv_rhs(0, x, ui, P_c), npsauv_rhs(0, x0, ui, P_0)
    np.testing.assert_allclose(a[:6], b[:6], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a[6:9], Vc, rtol=1e-12)


def test_horizontal_current_matches_the_npsauv_m_formula_for_level_flight():
    """phi = theta = 0, p = q = 0: npsauv.m's nu_c = Vc[cos(beta - psi), sin(beta - psi), 0] and
    Dnu_c = [v_c r, -u_c r, 0] are exact, so x_dot = Dnu_c + f_0(nu_r) with f_0 the current-free model."""
    Vc, beta, psi = 0.6, 0.7, -0.4
    P_c = npsauv_params(MSS, load_environment("mss", current_ned_m_s=[Vc * math.cos(beta), Vc * math.sin(beta), 0]))
    P_0 = npsauv_params(MSS, ENV)
    u_c, v_c = Vc * math.cos(beta - psi), Vc * math.sin(beta - psi)
    x = np.array([1.6, 0.1, 0.05, 0.0, 0.0, 0.07, 1, 2, 3, 0.0, 0.0, psi, 0.05, -0.03, 0.02, 0.02, 1200.0])
    ui = np.array([0.1, 0.0, 0.0, 0.0, 1000.0])
    x_r = x.copy()
    x_r[0] -= u_c
    x_r[1] -= v_c
    expect = npsauv_rhs(0, x_r, ui, P_0)[:6] + np.array([v_c * x[5], -u_c * x[5], 0, 0, 0, 0])
    np.testing.assert_allclose(npsauv_rhs(0, x, ui, P_c)[:6], expect, rtol=1e-12, atol=1e-14)


# ----------------------------------------------------------------------------- thrust mapping
def test_shaft_speed_closed_form_and_independent_of_u():
    P = npsauv_params()
    r2 = 0.5 * 1025.0 * 5.3**2
    n_expect = math.sqrt(100.0 / (r2 * 0.00385 * 0.012**2)) * 60 / (2 * math.pi)  # T = r2 Cd0 k^2 n^2
    assert n_expect == pytest.approx(1068.9, abs=0.1)
    for u in (0.5, 1.0, 2.5):
        assert shaft_speed_from_thrust(100.0, u, P) == pytest.approx(n_expect, rel=1e-9)
    assert shaft_speed_from_thrust(-100.0, 1.0, P) == pytest.approx(-n_expect, rel=1e-9)
    assert shaft_speed_from_thrust(1e5, 1.0, P) == 1500.0
    assert shaft_speed_from_thrust(-1e5, 1.0, P) == -1500.0
    assert shaft_speed_from_thrust(0.0, 1.0, P) == 0.0
    for bad_u in (0.0, -1.0, math.nan):
        with pytest.raises(ControlError, match="u = "):
            shaft_speed_from_thrust(100.0, bad_u, P)


@pytest.mark.parametrize("T", [50.0, 120.0, -30.0])
def test_shaft_speed_gives_the_net_force_T_in_the_full_model(T):
    """M (nu_dot(n(T)) - nu_dot(n = 0)) = [T, 0, 0, 0, 0, 0] when the eps terms vanish (delta_s = p = q = w = 0)."""
    P = npsauv_params()
    M = npsauv_mass_matrix(MSS, ENV)
    u = 1.431
    x = np.array([u, 0.04, 0.0, 0.0, 0.0, 0.02, 0, 0, 10, 0.05, 0.02, 0.3, 0.03, 0.0, 0.0, 0.0, 0.0])
    cmd = paper_inputs_to_full_commands(T, 0.03, 0.0, 0.0, u, P)
    x_T = x.copy()
    x_T[16] = cmd[4]
    dtau = M @ (npsauv_rhs(0, x_T, cmd, P) - npsauv_rhs(0, x, cmd, P))[:6]
    np.testing.assert_allclose(dtau, [T, 0, 0, 0, 0, 0], rtol=1e-9, atol=1e-9 * abs(T))


def test_paper_inputs_to_full_commands_ties_both_bow_planes():
    P = npsauv_params()
    cmd = paper_inputs_to_full_commands(80.0, 0.1, -0.05, 0.05, 1.4, P)
    np.testing.assert_array_equal(cmd[:4], [0.1, -0.05, 0.05, 0.05])
    assert cmd[4] == shaft_speed_from_thrust(80.0, 1.4, P)
    np.testing.assert_array_equal(NpsAuvModel().commands_from_paper_inputs([80.0, 0.1, -0.05, 0.05], 1.4), cmd)


def test_full_plant_top_speed_is_0p012_n_max():
    """prop = 0.012 n / u = 1 makes X_prop = 0: thrust equals hull drag at u = 0.012 * 1500 rpm = 1.885 m/s."""
    P = npsauv_params()
    u_max = 0.012 * 1500.0 * 2 * math.pi / 60
    assert u_max == pytest.approx(1.885, abs=1e-3)
    x = np.array([u_max, 0, 0, 0, 0, 0, 0, 0, 10, 0, 0, 0, 0, 0, 0, 0, 1500.0])
    ui = np.array([0, 0, 0, 0, 1500.0])
    assert abs(npsauv_rhs(0, x, ui, P)[0]) < 1e-9
    # level, straight: tau = [r2 Cd0 ((0.012 n)^2 - u^2), 0, ...] (u >> 1e-10), so u_dot = (M^-1)_00 tau_X
    Minv00 = np.linalg.inv(npsauv_mass_matrix(MSS, ENV))[0, 0]
    r2 = 0.5 * 1025.0 * 5.3**2
    for u in (1.0, 2.2):
        x[0] = u
        expect = Minv00 * r2 * 0.00385 * (u_max**2 - u**2)
        assert npsauv_rhs(0, x, ui, P)[0] == pytest.approx(expect, rel=1e-8)
    assert expect < 0.0  # decelerates above the top speed

"""Gains file (Sec. IV) and the controller's parameter set (10 % errors)."""

import math

import numpy as np
import pytest

from auvtrack.control.gains import GAIN_LABELS, BacksteppingGains, gains_record, load_gains
from auvtrack.control.perturb import ParameterError, perturb_vehicle
from auvtrack.errors import ConfigError
from auvtrack.vehicles import PAPER_MODEL_COEFFICIENTS, load_vehicle


def test_paper_gains_sec_iv():
    g = load_gains()
    assert (g.k, g.k1, g.c_zu1) == (3, 3, 3)
    assert (g.k2, g.k3, g.c_zq1) == (2, 2, 2)
    assert (g.c_zu3, g.c_zr1, g.c_zr3, g.c_zq3) == (1, 1, 1, 1)
    assert (g.c_p, g.c_r, g.c_q) == (0.05, 0.05, 0.1)
    assert g.fin_limit_deg == 30.0
    p = gains_record(g)
    assert p._fields == GAIN_LABELS and (p.k, p.c_r, p.wrap_angles) == (3.0, 0.05, 0.0)
    with pytest.raises(AttributeError):
        p.k = 1.0  # records are immutable
    assert p.cos_theta_min == pytest.approx(math.cos(math.radians(85)))


def test_gains_reject_unknown_keys_and_nonpositive(tmp_path):
    f = tmp_path / "g.toml"
    f.write_text(
        "[gains]\nk=3\nk1=3\nk2=2\nk3=2\nc_zu1=3\nc_zu3=1\nc_zq1=2\nc_zq3=1\nc_zr1=1\nc_zr3=1\n"
        "c_p=0.05\nc_q=0.1\nc_r=0.05\nlambda=1\n"
    )
    with pytest.raises(ConfigError, match="unknown key 'lambda'"):
        load_gains(f)
    with pytest.raises(ConfigError, match="c_r must be a finite number > 0"):
        BacksteppingGains(c_r=-0.05)


def test_perturb_default_plus_ten_percent():
    v = load_vehicle()
    c = perturb_vehicle(v)
    for name in PAPER_MODEL_COEFFICIENTS:
        assert c.hydro[name] == pytest.approx(1.1 * v.hydro[name], rel=1e-15)
    assert c.rigid_body.mass_kg == v.rigid_body.mass_kg
    assert v.hydro["Yr"] == 0.03  # original untouched


def test_perturb_minus_random_and_rigid_body():
    v = load_vehicle()
    m = perturb_vehicle(v, ParameterError(signs="minus", hydro_fraction=0.2))
    assert m.hydro["Ndr"] == pytest.approx(0.8 * v.hydro["Ndr"])
    r1 = perturb_vehicle(v, ParameterError(signs="random", seed=3))
    r2 = perturb_vehicle(v, ParameterError(signs="random", seed=3))
    r3 = perturb_vehicle(v, ParameterError(signs="random", seed=4))
    ratios = np.array([r1.hydro[n] / v.hydro[n] for n in PAPER_MODEL_COEFFICIENTS])
    assert set(np.round(ratios, 12)) == {0.9, 1.1}
    assert dict(r1.hydro) == dict(r2.hydro) and dict(r1.hydro) != dict(r3.hydro)
    rb = perturb_vehicle(v, ParameterError(hydro_fraction=0.0, rigid_body_fraction=0.05))
    assert rb.rigid_body.mass_kg == pytest.approx(1.05 * v.rigid_body.mass_kg)
    assert rb.hydro["Yr"] == v.hydro["Yr"]
    with pytest.raises(ConfigError, match="seed"):
        ParameterError(signs="random")

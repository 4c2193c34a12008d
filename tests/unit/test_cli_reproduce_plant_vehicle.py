"""``auvtrack reproduce --vehicle remus100-mss --plant full``: routed by the plant registry (the vehicle's
full plant is ``remus100``), Sec. IV on the REMUS helix with the vehicle-scaled initial error; what is not
available is a one-line error (exit 2)."""

import json

import numpy as np
import pytest

from auvtrack.analysis.remus_runs import section_iv_scaled_error
from auvtrack.models.paper import STATE_LABELS
from auvtrack.planning import builtin_scenario, load_scenario
from auvtrack.vehicles import load_any_vehicle


def test_builtin_remus_helix_is_the_example(repo_root):
    a, b = builtin_scenario("remus-helix"), load_scenario(repo_root / "examples" / "remus-helix.toml")
    assert a.curve == b.curve and a.vehicle.name == b.vehicle.name and a.plant_vehicle == b.plant_vehicle
    assert (a.duration_s, a.dt_s, a.fin_limit_rad, a.mode) == (b.duration_s, b.dt_s, b.fin_limit_rad, b.mode)


def test_reproduce_pid_los_on_the_remus_full_plant(tmp_path, auvtrack_cli):
    out = tmp_path / "r"
    r = auvtrack_cli(
        ["reproduce", "--vehicle", "remus100-mss", "--plant", "full", "--controller", "pid-los", "--duration", "2",
         "--error-signs", "-", "--out", str(out), "--no-figures", "--no-report", "--json"]
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "pid-los" / "summary.json").read_text())
    assert summary["variant"] == "pid-los" and summary["status"] == "ok"
    assert (out / "claims.md").exists()
    ref = builtin_scenario("remus-helix").plan(duration=2.0, dt=0.01)
    speed = float(np.linalg.norm(ref.state[0][:3]))
    e0 = section_iv_scaled_error(load_any_vehicle("remus100-mss").length, speed, "-")
    written = [summary["initial_error"][k] for k in STATE_LABELS]
    assert np.allclose(written, e0, rtol=0.0, atol=1e-15)
    assert written[6] < 0.0  # the signs given, not the default '+'


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--controller", "printed"], "--controller printed is not available on --vehicle remus100-mss --plant full"),
        (["--controller", "pid-los", "--reference", "paper"], "flies the shipped scenario remus-helix"),
    ],
)
def test_what_is_not_available_is_one_line(tmp_path, auvtrack_cli, args, message):
    r = auvtrack_cli(["reproduce", "--vehicle", "remus100-mss", "--plant", "full", "--out", str(tmp_path / "x"), *args])
    assert r.returncode == 2
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("auvtrack: error: ") and message in lines[0]
    assert not (tmp_path / "x").exists()

"""Instructions per step of the compiled kernels (valgrind callgrind), deterministic on a loaded box.

Wall-clock rates on a shared machine move by +-15 % between runs; the number of instructions a
kernel executes does not.  Each workload runs in a fresh interpreter under
``valgrind --tool=callgrind`` twice, with ``n1`` and ``n2`` steps, after a native warm-up run
that fills the numba cache (so neither counted run compiles).  Both counted runs do the same
set-up (imports, cache load, arrays sized for ``n2``), so the difference of the two totals over
``n2 - n1`` is the cost of one step alone: import, cache load and compilation cancel.

Workloads (the kernels behind ``step_rate.py``, ``closed_loop.py`` and ``campaign_rate.py``):

* ``step``: ``open_loop_paper``, one RK4 step of model (6), inputs held;
* ``batch``: ``open_loop_paper_batch``, 64 vehicles (per vehicle-step; NUMBA_NUM_THREADS=1);
* ``closed_loop``: ``closed_loop_paper``, model (6) + backstepping law, corrected variant, 10 %
  parameter errors, Sec. IV initial errors, trim helix (the ``closed_loop.py`` case, kernel only);
* ``closed_loop_batch``: ``closed_loop_paper_batch``, 8 such runs (the campaign's kernel;
  per vehicle-step, NUMBA_NUM_THREADS=1).

    python benchmarks/instructions.py [--new .] [--old /path/to/old/checkout] [--only step closed_loop]

Each tree runs against its own ``src`` (``PYTHONPATH``) and its own numba cache
(``<tree>/.numba_cache``).  Prints one JSON object: instructions per step for each tree and the
ratio old / new (> 1: the new tree executes fewer instructions per step).  Needs valgrind; a
closed-loop workload takes ~1 min under callgrind.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

# workload: (n1, n2) steps of the counted runs
WORKLOADS = {
    "step": (2_000, 42_000),
    "batch": (20, 320),
    "closed_loop": (500, 5_500),
    "closed_loop_batch": (100, 700),
}
BATCH_OPEN = 64
BATCH_CLOSED = 8


def _open_loop_setup():
    import numpy as np

    from auvtrack.models import PaperModel

    x0 = np.array([1.431, -0.0448, 4.4e-4, 4.19e-3, -1.3e-4, 0.0196, 70.0, 0.0, 0.0, -6.7e-3, -0.211, 1.6])
    tau = np.array([350.0, 0.02, 0.01, -0.01])
    return np.asarray(x0), tau, PaperModel().params


def _closed_loop_setup(n_max: int):
    import math

    from auvtrack.analysis.reproduction import initial_error
    from auvtrack.analysis.trim import steady_helix
    from auvtrack.control import BacksteppingController, perturb_vehicle
    from auvtrack.models.kinematics import DEFAULT_PITCH_MARGIN_RAD
    from auvtrack.models.paper import paper_params
    from auvtrack.simulation._common import controller_kernel_arguments
    from auvtrack.vehicles import load_environment, load_vehicle

    v = load_vehicle()
    P = paper_params(v, load_environment())
    dt = 0.01
    ref = steady_helix(P, dt=dt, duration=n_max * dt)
    ctrl = BacksteppingController(vehicle=perturb_vehicle(v), variant="corrected")
    cstate, cparams, gains, variant = controller_kernel_arguments(ctrl)
    x0 = ref.state[0] + initial_error("+")
    limits = (v.actuators.fin_limit_rad, v.actuators.fin_rate_limit_rad_s, math.pi / 2 - DEFAULT_PITCH_MARGIN_RAD)
    return dict(
        cstate=cstate, x0=x0, ref=ref.state, ref_dot=ref.state_dot, P=P, cparams=cparams, gains=gains,
        variant=int(variant), dt=dt, limits=limits,
    )  # fmt: skip


def _run_workload(name: str, n: int, n_max: int) -> None:
    """Runs ``name`` with ``n`` steps; the set-up is that of ``n_max`` steps whatever ``n``."""
    import numpy as np

    if name in ("step", "batch"):
        from auvtrack.models.paper import paper_params_array
        from auvtrack.simulation._kernels.paper import open_loop_paper, open_loop_paper_batch

        x0, tau, P = _open_loop_setup()
        if name == "step":
            taus = np.tile(tau, (n_max, 1))
            xs = np.empty((n_max + 1, 12))
            done = open_loop_paper(x0, taus, P, 0.01, n, xs)
            assert done == n, done
        else:
            B = BATCH_OPEN
            fin, steps = np.empty((B, 12)), np.empty(B, np.int64)
            open_loop_paper_batch(
                np.tile(x0, (B, 1)), np.tile(tau, (B, 1)), paper_params_array([P] * B), 0.01, n, fin, steps
            )
            assert (steps == n).all(), steps
        return
    from auvtrack.records import record_array
    from auvtrack.simulation._kernels.loop import N_RUN_STATS, closed_loop_paper, closed_loop_paper_batch

    a = _closed_loop_setup(n_max)
    fin_limit, fin_rate, pitch_limit = a["limits"]
    common = (a["variant"], a["dt"], n, fin_limit, fin_rate, pitch_limit, 0.2, 1000.0)
    M = n_max + 1
    if name == "closed_loop":
        out = (np.empty((M, 12)), np.empty((M, 4)), np.empty((M, 4)), np.empty(M), np.zeros(N_RUN_STATS))
        status, last = closed_loop_paper(
            a["cstate"], a["x0"], a["ref"], a["ref_dot"], a["P"], a["cparams"], a["gains"], *common, *out
        )
    else:
        from auvtrack.models.paper import paper_params_array

        B = BATCH_CLOSED
        rb = (np.ascontiguousarray(a["ref"][None]), np.ascontiguousarray(a["ref_dot"][None]), np.zeros(B, np.int64))
        recs = (
            paper_params_array([a["P"]] * B),
            paper_params_array([a["cparams"]] * B),
            record_array(type(a["gains"]), [a["gains"]] * B),
        )
        out = (
            np.empty((B, M, 12)),
            np.empty((B, M, 4)),
            np.empty((B, M, 4)),
            np.empty((B, M)),
            np.zeros((B, N_RUN_STATS)),
        )
        st_last = (np.empty(B, np.int64), np.empty(B, np.int64))
        cs = np.tile(a["cstate"], (B, 1))
        closed_loop_paper_batch(cs, np.tile(a["x0"], (B, 1)), *rb, *recs, *common, 1, *out, *st_last)
        status, last = int(st_last[0].max()), int(st_last[1].min())
    assert status == 0 and last == n, (status, last)


def _host_target() -> dict[str, str]:
    """This machine's CPU name and features as numba sees them, pinned for the counted runs: under
    valgrind the CPU reports other features, which would change numba's cache key (a recompile in
    the counted run) and the code; pinned, valgrind runs the native code from the warm cache."""
    import llvmlite.binding as ll
    from numba.core.codegen import get_host_cpu_features
    from numba.core.config import CPU_NAME

    return {"NUMBA_CPU_NAME": CPU_NAME or ll.get_host_cpu_name(), "NUMBA_CPU_FEATURES": get_host_cpu_features()}


def _count(tree: Path, name: str, n: int, n_max: int, valgrind: bool) -> int:
    env = dict(
        os.environ,
        PYTHONPATH=str(tree / "src"),
        NUMBA_CACHE_DIR=str(tree / ".numba_cache"),
        NUMBA_NUM_THREADS="1",
        PYTHONHASHSEED="0",
        **_host_target(),
    )
    cmd = [sys.executable, __file__, "--run", name, str(n), str(n_max)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        if valgrind:
            cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--dump-line=no", *cmd]
        subprocess.run(cmd, env=env, cwd=tree, check=True, capture_output=True, text=True)
        if not valgrind:
            return 0
        m = re.search(r"^(?:totals|summary):\s*(\d+)", out.read_text(), re.MULTILINE)
        assert m, "no totals in the callgrind output"
        return int(m.group(1))


def measure(tree: Path, name: str) -> float:
    """Instructions per (vehicle-)step of workload ``name`` in ``tree``."""
    n1, n2 = WORKLOADS[name]
    _count(tree, name, n1, n2, valgrind=False)  # warm-up: fill the tree's numba cache
    i1 = _count(tree, name, n1, n2, valgrind=True)
    i2 = _count(tree, name, n2, n2, valgrind=True)
    per_run = {"batch": BATCH_OPEN, "closed_loop_batch": BATCH_CLOSED}.get(name, 1)
    return (i2 - i1) / ((n2 - n1) * per_run)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--new", type=Path, default=Path(__file__).resolve().parents[1])
    ap.add_argument("--old", type=Path, default=None)
    ap.add_argument("--only", nargs="*", default=list(WORKLOADS), choices=list(WORKLOADS))
    ap.add_argument("--run", nargs=3, metavar=("WORKLOAD", "N", "N_MAX"), help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.run:
        _run_workload(a.run[0], int(a.run[1]), int(a.run[2]))
        return
    trees = {"new": a.new.resolve()} | ({"old": a.old.resolve()} if a.old else {})
    res: dict = {label: str(t) for label, t in trees.items()} | {"instructions_per_step": {}}
    for name in a.only:
        row = {label: measure(t, name) for label, t in trees.items()}
        if "old" in row:
            row["ratio_old_over_new"] = row["old"] / row["new"]
        res["instructions_per_step"][name] = row
        print(name, json.dumps(row), file=sys.stderr, flush=True)
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()

"""Shared fixtures."""

import contextlib
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


# A tiny campaign (about 1 s), shared by the campaign report tests: two controllers, strong initial errors and a 2 m divergence threshold,
# so that the outcomes differ (ok, diverged, surge_too_low) and the parameter error varies.
TINY_CAMPAIGN_SPEC = """
[campaign]
name = "report-test"
runs = {runs}
master_seed = 5
[scenario]
duration_s = {duration}
dt_s = 0.01
divergence_m = 2.0
[[controller]]
name = "bs"
kind = "printed"
[[controller]]
name = "pid-los"
kind = "pid-los"
[sample.parameter_error]
fraction = {{uniform = [0.0, 0.3]}}
signs = "random"
[sample.initial_error]
signs = "random"
scale = {{uniform = [0.5, 4.0]}}
[metrics]
envelope_dt_s = 0.5
worst_runs = 3
"""


@pytest.fixture(scope="session")
def tiny_campaign_spec():
    """``write(directory, runs=8, duration=10.0) -> Path``: a tiny campaign spec with mixed outcomes."""

    def write(directory: Path, runs: int = 8, duration: float = 10.0) -> Path:
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / "tiny.toml"
        path.write_text(TINY_CAMPAIGN_SPEC.format(runs=runs, duration=duration), encoding="utf-8")
        return path

    return write


def _auvtrack_in_process(argv, cwd=None) -> subprocess.CompletedProcess:
    """``auvtrack ARGV`` run in this process (``presentation.cli.main``, the code ``python -m auvtrack`` and the
    console script run), with its exit code and its stdout/stderr text.  Running it here shares the compiled
    kernels and the imports between tests; the installed script itself runs as a subprocess in
    tests/unit/test_console_script.py."""
    from auvtrack.presentation.cli import main

    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(list(argv))
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        os.chdir(old)
    return subprocess.CompletedProcess(list(argv), code, out.getvalue(), err.getvalue())


@pytest.fixture(scope="session")
def auvtrack_script() -> Path:
    """The installed ``auvtrack`` console script (beside this interpreter, else on PATH).  Missing: a failure in CI
    (``CI=true``: `.ci/run` installs the package, so the script must be there), a skip elsewhere (e.g. a source
    checkout run without installing)."""
    exe = Path(sys.executable).with_name("auvtrack")
    if not exe.exists():
        found = shutil.which("auvtrack")
        exe = Path(found) if found else exe
    if not exe.exists():
        if os.environ.get("CI") == "true":
            pytest.fail("no installed `auvtrack` console script, but CI must test the installed command")
        pytest.skip("no installed `auvtrack` console script (pip install -e . installs it)")
    return exe


@pytest.fixture(scope="session")
def auvtrack_run(auvtrack_script, repo_root):
    """``auvtrack_run(*args, cwd=repo root, timeout=900, env=None)`` -> CompletedProcess of the installed console
    script (``auvtrack_script``) run as a fresh process, text output captured."""

    def run(*args: str, cwd=None, timeout: float = 900, env=None) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(auvtrack_script), *map(str, args)],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd=repo_root if cwd is None else cwd,
            env=env,
            check=False,
        )

    return run


@pytest.fixture(scope="session")
def auvtrack_cli():
    """``auvtrack_cli(argv, cwd=None)`` -> CompletedProcess (returncode, stdout, stderr) of an in-process run."""
    return _auvtrack_in_process


# docs/errata.md section 2: the 27 coefficients of model (6) (Healey & Lienard, the values of MSS npsauv.m),
# typed here independently of the shipped data files; the vehicle loader and model (6) tests check the files
# against them.
ERRATA_PAPER_COEFFICIENTS = dict(
    Xudot=-7.6e-3,
    Xwq=-0.2,
    Xvr=0.02,
    Xvv=0.053,
    Xuu=-0.00385,
    Yvdot=-0.055,
    Yr=0.03,
    Ywp=0.23,
    Yv=-0.1,
    Zwdot=-0.24,
    Zq=-0.14,
    Zvp=-0.048,
    Zw=-0.3,
    Kpdot=-1e-3,
    Kqr=0.017,
    Kp=-0.011,
    Mqdot=-0.017,
    Mpr=5e-3,
    Muq=-0.068,
    Muw=0.1,
    Mds=-0.041,
    Mdb=3.5e-3,
    Nrdot=-3.4e-3,
    Npq=-0.021,
    Nv=-7.4e-3,
    Nr=-0.016,
    Ndr=-0.013,
)


@pytest.fixture(scope="session")
def errata_paper_coefficients() -> dict[str, float]:
    """The 27 coefficients of model (6) from docs/errata.md section 2 (a fresh copy per call site)."""
    return dict(ERRATA_PAPER_COEFFICIENTS)


@pytest.fixture(scope="session")
def campaign_table():
    """``campaign_table(directory) -> DataFrame``: a campaign's stored results in (run_id, controller) order."""

    def read(directory: Path):
        from auvtrack.campaign import CampaignStore

        df = CampaignStore(directory).read_results()
        return df.sort_values(["run_id", "controller"]).reset_index(drop=True)

    return read


@pytest.fixture(scope="session")
def campaign_process():
    """``campaign_process(spec, out, batches, *extra) -> Popen``: ``python -m auvtrack campaign SPEC --out OUT
    --workers 0 --batch-size 1 -q --no-figures *EXTRA`` started as a separate process (to be killed or locked
    against; its command line is ``proc.args``), returned once it has written ``batches`` batch files (or after 60 s)."""

    def start(spec: Path, out: Path, batches: int, *extra: str) -> subprocess.Popen:
        import sys
        import time

        cmd = [sys.executable, "-m", "auvtrack", "campaign", str(spec), "--out", str(out), "--workers", "0",
               "--batch-size", "1", "-q", "--no-figures", *extra]  # fmt: skip
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and len(list((out / "results").glob("batch-*.parquet"))) < batches:
                time.sleep(0.01)
        except BaseException:
            proc.kill()
            proc.wait(timeout=30)
            raise
        return proc

    return start


def _remus_helix_case(duration: float, dt: float):
    """(design vehicle, its environment, REMUS plant, remus-helix reference, x0 with the "+" vehicle-scaled Sec. IV error)."""
    import numpy as np

    from auvtrack.analysis.remus_runs import section_iv_scaled_error
    from auvtrack.planning import load_scenario, plan
    from auvtrack.vehicles import load_any_vehicle, load_environment, load_vehicle

    dv = load_vehicle("remus100-design")
    de = load_environment(dv.default_environment)
    pv = load_any_vehicle("remus100-mss")
    sc = load_scenario(Path(__file__).resolve().parents[1] / "examples" / "remus-helix.toml")
    ref = plan(
        sc.curve, mode=sc.mode, duration=duration, dt=dt, vehicle=dv, environment=de, fin_limit_rad=sc.fin_limit_rad
    )
    r0 = np.asarray(ref.state[0])
    x0 = r0 + section_iv_scaled_error(pv.length, float(np.linalg.norm(r0[:3])), "+")
    return dv, de, pv, ref, x0


@pytest.fixture(scope="session")
def remus_helix_case():
    """``remus_helix_case(duration, dt)`` -> (design vehicle, its environment, REMUS 100 plant, remus-helix reference
    planned on the design model, x0 = reference + the "+" vehicle-scaled Sec. IV error)."""
    return _remus_helix_case

"""The campaign directory contract (issue #9): an exclusive lock, no manifest after a failed start,
unreadable batch files quarantined on resume with identical results, duplicated runs refused by
`report`, memory refused before allocating, a Dask cluster that a plain client cannot use, and
scheduler addresses that fail fast.  Tiny campaigns (seconds)."""

from __future__ import annotations

import gc
import json
import os
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request

import pandas as pd
import pytest

from auvtrack.campaign import CampaignStore, load_campaign_spec, run_campaign
from auvtrack.campaign._engine import check_memory, memory_estimate
from auvtrack.errors import ConfigError
from auvtrack.presentation.cli import main

SPEC = """
[campaign]
name = "store-test"
runs = {runs}
master_seed = 23
[scenario]
trajectory = "{trajectory}"
duration_s = {duration}
dt_s = {dt}
divergence_m = 5.0
[[controller]]
kind = "printed"
{gains}
[[controller]]
kind = "pid-los"
[sample.parameter_error]
fraction = {{uniform = [0.0, 0.2]}}
[sample.initial_error]
signs = "random"
scale = {{uniform = [0.5, 3.0]}}
[metrics]
envelope_dt_s = 0.5
"""


def _write(tmp_path, runs=6, duration=4.0, dt=0.01, trajectory="paper-helix", gains="", name="c.toml"):
    p = tmp_path / name
    p.write_text(SPEC.format(runs=runs, duration=duration, dt=dt, trajectory=trajectory, gains=gains))
    return p


def _cli(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def _one_error_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("auvtrack: error: "), err
    assert "Traceback" not in err
    return lines[0]


# ----------------------------------------------------------------------------- lock


def test_a_second_campaign_on_the_same_directory_exits_2_naming_the_holder(tmp_path, capsys, campaign_process):
    path = _write(tmp_path, runs=2000, duration=100.0)  # the holder would run for many minutes
    out = tmp_path / "d"
    proc = campaign_process(path, out, 1, "--no-report")
    try:
        assert (out / ".lock").read_text().strip() == str(proc.pid)
        t0 = time.monotonic()
        code, _, err = _cli(["campaign", path, "--out", out, "--workers", "0", "-q", "--no-figures"], capsys)
        assert code == 2 and time.monotonic() - t0 < 30.0  # at once (spec loading only), not after the holder
        assert f"in use by another campaign (PID {proc.pid})" in _one_error_line(err)
        assert proc.poll() is None  # the first campaign was not disturbed
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    # the lock dies with its holder: the same command resumes, and no run is stored twice
    store = CampaignStore(out)
    assert store.duplicated_run() is None
    store.lock()
    store.unlock()


# ----------------------------------------------------------------------------- failed starts


def test_failed_starts_leave_nothing_behind_and_the_fixed_spec_runs(tmp_path, capsys, repo_root):
    bad_traj = tmp_path / "traj.toml"
    bad_traj.write_text("[scenario]\nname = 'x'\n[curve]\nkind = 'helix'\nradius_m = -3.0\n")
    path = _write(tmp_path, runs=2, duration=2.0, trajectory="traj.toml")
    out = tmp_path / "o"
    code, _, err = _cli(["campaign", path, "--out", out, "--workers", "0", "-q", "--no-figures"], capsys)
    assert code == 2 and "radius_m" in _one_error_line(err), err
    assert not out.exists()
    bad_gains = tmp_path / "g.toml"
    bad_gains.write_text("this is not = = toml\n")
    path = _write(tmp_path, runs=2, duration=2.0, gains='gains = "g.toml"')
    out.mkdir()  # an existing directory is kept, but holds no manifest
    code, _, err = _cli(["campaign", path, "--out", out, "--workers", "0", "-q", "--no-figures"], capsys)
    assert code == 2 and "g.toml" in _one_error_line(err)
    assert not (out / "manifest.json").exists() and not (out / "results").exists()
    path = _write(tmp_path, runs=2, duration=2.0)  # the fixed spec is not "a changed spec"
    code, _, err = _cli(["campaign", path, "--out", out, "--workers", "0", "-q", "--no-figures", "--no-report"], capsys)
    assert code == 0, err
    assert json.loads((out / "summary.json").read_text())["runs_done"] == 2


def test_unreachable_or_malformed_scheduler_fails_fast_with_one_line(tmp_path, capsys):
    path = _write(tmp_path, runs=2, duration=2.0)
    for addr, match in (
        ("not-an-address", "is not a Dask scheduler address"),
        ("tcp://127.0.0.1:1", "cannot reach the Dask scheduler at tcp://127.0.0.1:1"),
        ("tls://127.0.0.1:1", "needs --security FILE"),
    ):
        t0 = time.monotonic()
        code, _, err = _cli(["campaign", path, "--out", tmp_path / "s", "--scheduler", addr, "-q"], capsys)
        assert code == 2 and time.monotonic() - t0 < 8.0
        assert match in _one_error_line(err)
        assert not (tmp_path / "s").exists()


def test_a_manifest_that_is_not_an_object_is_one_line(tmp_path, capsys):
    path = _write(tmp_path, runs=2, duration=2.0)
    out = tmp_path / "m"
    out.mkdir()
    (out / "manifest.json").write_text("[1, 2, 3]")
    code, _, err = _cli(["campaign", path, "--out", out, "--workers", "0", "-q"], capsys)
    assert code == 2 and "not a campaign manifest" in _one_error_line(err)
    code, _, err = _cli(["campaign", "rerun", out, "0"], capsys)
    assert code == 2 and "not a campaign manifest" in _one_error_line(err)
    assert json.loads((out / "manifest.json").read_text()) == [1, 2, 3]  # left as it was


def test_duration_above_the_cap_is_refused_from_the_cli(tmp_path, capsys):
    path = _write(tmp_path, runs=2, duration=2.0)
    code, _, err = _cli(["campaign", path, "--out", tmp_path / "x", "--duration", "1e9", "-q"], capsys)
    assert code == 2 and "above the campaign maximum 3600 s" in _one_error_line(err)
    assert not (tmp_path / "x").exists()


# ----------------------------------------------------------------------------- memory


def test_memory_is_refused_before_allocating_with_the_number_and_the_fix(tmp_path, capsys):
    path = _write(tmp_path, runs=4, duration=3600.0, dt=1e-5)  # 3.6e8 steps: hundreds of GiB
    code, _, err = _cli(["campaign", path, "--out", tmp_path / "big", "--workers", "0", "-q"], capsys)
    line = _one_error_line(err)
    assert code == 2 and "GiB of memory" in line and "longer dt_s" in line
    assert not (tmp_path / "big").exists()
    spec = load_campaign_spec(_write(tmp_path, runs=4, duration=4.0))
    need = memory_estimate(spec, processes=2, batch_size=2, n_references=1)
    assert check_memory(spec, processes=2, batch_size=2, available=need) == need
    with pytest.raises(ConfigError, match=r"needs about .* GiB .* but 0.0 GiB is available"):
        check_memory(spec, processes=2, batch_size=2, available=need - 1)


def test_memory_estimate_bounds_what_a_campaign_allocates(tmp_path):
    """Cross-check of the estimate against tracemalloc's peak of planning + one batch (plain loop)."""
    import tracemalloc

    from auvtrack.campaign import plan_references, simulate_runs
    from auvtrack.campaign._run import warm_up

    spec = load_campaign_spec(_write(tmp_path, runs=8, duration=20.0))
    warm_up()
    tracemalloc.start()
    try:
        refs = plan_references(spec)
        simulate_runs(spec, list(range(8)), refs)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    est = memory_estimate(spec, processes=1, batch_size=8, n_references=1)
    assert peak <= est <= 4 * peak, (peak, est)


# ----------------------------------------------------------------------------- resume and report


def test_truncated_batch_file_is_quarantined_and_resume_equals_a_clean_run(tmp_path, capsys, campaign_table):
    path = _write(tmp_path, runs=6)
    run_campaign(load_campaign_spec(path), tmp_path / "clean", workers=0, batch_size=4)
    out = tmp_path / "cut"
    run_campaign(load_campaign_spec(path), out, workers=0, batch_size=2)
    victim = sorted((out / "results").glob("batch-*.parquet"))[1]
    data = victim.read_bytes()
    victim.write_bytes(data[: len(data) // 2])
    code, _, err = _cli(["campaign", path, "--out", out, "--workers", "0", "-q", "--no-figures", "--no-report"], capsys)
    assert code == 0, err
    assert f"unreadable result file {victim} moved to {out / 'quarantine' / victim.name}" in err
    assert (out / "quarantine" / victim.name).read_bytes() == data[: len(data) // 2]
    pd.testing.assert_frame_equal(campaign_table(out), campaign_table(tmp_path / "clean"), check_exact=True)
    a, b = (json.loads((d / "summary.json").read_text()) for d in (out, tmp_path / "clean"))
    a.pop("started_at")
    b.pop("started_at")
    assert a == b


def test_report_refuses_a_campaign_directory_with_duplicated_runs(tmp_path, capsys):
    path = _write(tmp_path, runs=4)
    out = tmp_path / "dup"
    run_campaign(load_campaign_spec(path), out, workers=0, batch_size=2)
    first = sorted((out / "results").glob("batch-*.parquet"))[0]
    (out / "results" / "batch-0000000-0000009.parquet").write_bytes(first.read_bytes())
    code, _, err = _cli(["report", out], capsys)
    assert code == 2 and "run 0 is stored more than once" in _one_error_line(err)
    assert not (out / "report.html").exists()


# ----------------------------------------------------------------------------- controllers


def test_controller_option_selects_by_the_one_vocabulary(tmp_path, capsys):
    path = _write(tmp_path, runs=2, duration=2.0)
    out = tmp_path / "c"
    code, _, err = _cli(
        [
            "campaign",
            path,
            "--out",
            out,
            "--workers",
            "0",
            "-q",
            "--no-figures",
            "--no-report",
            "--controller",
            "corrected",
            "--controller",
            "printed",
        ],
        capsys,
    )
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert list(s["controllers"]) == ["corrected", "printed"] and s["primary_controller"] == "corrected"
    code, out_text, err = _cli(["campaign", "rerun", out, "1", "--controller", "corrected"], capsys)
    assert code == 0 and "matches the campaign row: True" in out_text, err
    code, _, err = _cli(["campaign", path, "--out", tmp_path / "c2", "--controller", "backstepping", "-q"], capsys)
    assert code == 2 and "--controller 'backstepping'" in _one_error_line(err)


# ----------------------------------------------------------------------------- Dask security

# Dask's refused or closed comms leave sockets for the garbage collector (a ResourceWarning that the
# suite's "error" filter would raise in whichever later test the collector runs): collect them here.
_DASK_SOCKETS = [
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
    pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
]


def _apply(marks):
    def deco(f):
        for m in marks:
            f = m(f)
        return f

    return deco


@_apply(_DASK_SOCKETS)
def test_a_plain_dask_client_cannot_use_a_running_campaign(tmp_path):
    from distributed import Client
    from distributed.client import default_client
    from distributed.security import Security

    spec = load_campaign_spec(_write(tmp_path, runs=4, duration=2.0))
    seen = {}

    def probe(p):
        if seen:
            return
        c = default_client()
        addr = c.scheduler.address
        seen["address"] = addr
        seen["local_directory"] = c.run(lambda dask_worker: dask_worker.local_directory)
        for kwargs in (
            dict(address=addr.replace("tls://", "tcp://")),  # plain TCP
            dict(address=addr, security=Security.temporary()),
        ):  # another key
            t0 = time.monotonic()
            with pytest.raises((OSError, TimeoutError)):
                Client(timeout="3s", **kwargs)
            seen.setdefault("refused_in", []).append(time.monotonic() - t0)
        port = c.scheduler_info()["services"].get("dashboard")
        if port:
            with pytest.raises(urllib.error.HTTPError) as exc:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/info/main/workers.html", timeout=3)
            seen["http_status"] = exc.value.code

    out = tmp_path / "dask"
    run_campaign(spec, out, workers=1, batch_size=2, progress=probe)
    assert seen["address"].startswith("tls://127.0.0.1:") and not seen["address"].endswith(":8786")
    assert len(seen["refused_in"]) == 2 and max(seen["refused_in"]) < 20  # refused, not hung
    assert seen["http_status"] == 404  # no HTTP routes without --dashboard
    assert all(str(d).startswith(str(out / ".dask")) for d in seen["local_directory"].values())
    assert not (out / ".dask").exists()  # removed at the end
    gc.collect()


def test_quiet_campaign_on_dask_prints_nothing(tmp_path):
    """-q: no progress and no Dask chatter (the old 'port 8787 in use' warning), even with a port taken."""
    import socket

    path = _write(tmp_path, runs=2, duration=2.0)
    s = socket.socket()
    try:
        s.bind(("127.0.0.1", 8787))
        s.listen()
    except OSError:
        pass  # already taken: the case itself
    try:
        env = dict(os.environ, PYTHONWARNINGS="default")
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "auvtrack",
                "campaign",
                str(path),
                "--out",
                str(tmp_path / "q"),
                "--workers",
                "1",
                "-q",
                "--no-figures",
                "--no-report",
            ],
            capture_output=True,
            text=True,
            timeout=180,
            env=env,
        )
    finally:
        s.close()
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and r.stderr == ""


@_apply(_DASK_SOCKETS)
def test_external_tls_scheduler_with_a_security_file(tmp_path, capsys, campaign_table):
    """--scheduler tls://... --security FILE runs on an existing cluster; without the file it is one line."""
    import logging

    from distributed import LocalCluster
    from distributed.security import Security

    sec = Security.temporary()
    (tmp_path / "ca.pem").write_text(sec.tls_ca_file)
    (tmp_path / "client.pem").write_text(sec.tls_client_cert)
    (tmp_path / "client-key.pem").write_text(sec.tls_client_key)
    (tmp_path / "tls.toml").write_text('[tls]\nca_file = "ca.pem"\ncert = "client.pem"\nkey = "client-key.pem"\n')
    (tmp_path / "bad.toml").write_text('[tls]\nca_file = "nope.pem"\ncert = "client.pem"\n')
    path = _write(tmp_path, runs=3, duration=2.0)
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        host="127.0.0.1",
        protocol="tls",
        security=sec,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        addr = cluster.scheduler_address
        code, _, err = _cli(
            ["campaign", path, "--out", tmp_path / "b", "--scheduler", addr, "--security", tmp_path / "bad.toml", "-q"],
            capsys,
        )
        assert code == 2 and "'nope.pem': file not found" in _one_error_line(err)
        code, _, err = _cli(
            [
                "campaign",
                path,
                "--out",
                tmp_path / "e",
                "--scheduler",
                addr,
                "--security",
                tmp_path / "tls.toml",
                "-q",
                "--no-figures",
                "--no-report",
            ],
            capsys,
        )
        assert code == 0, err
    run_campaign(load_campaign_spec(path), tmp_path / "loop", workers=0)
    pd.testing.assert_frame_equal(campaign_table(tmp_path / "e"), campaign_table(tmp_path / "loop"), check_exact=True)
    gc.collect()

"""The error contract, as a user meets it: environment failures and bad sizes end as one line
``auvtrack: error: ...`` with exit 2 and nothing partial left; ``--out`` is never mixed or clobbered."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import tempfile
from pathlib import Path

import pytest

from auvtrack.presentation._outdir import MARKER

FAST = ["--builtin", "paper-helix", "--duration", "2", "--no-figures", "-q"]


@pytest.fixture
def run(auvtrack_cli):
    """``auvtrack ARGS`` in this process (tests/conftest.py)."""
    return lambda *args, cwd=None: auvtrack_cli(args, cwd=cwd)


def assert_one_line_exit_2(r, *patterns):
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("auvtrack: error: "), r.stderr
    assert "Traceback" not in r.stderr
    for p in patterns:
        assert p in r.stderr, r.stderr


@contextlib.contextmanager
def tmpfs(options: str):
    """A fresh tmpfs mounted with ``options``.  Not possible: a failure in CI (``CI=true``: CI runs as root and
    these full-disk / read-only tests must run there), a skip with the reason elsewhere (a developer's
    unprivileged checkout cannot make a full or read-only disk otherwise)."""
    unable = pytest.fail if os.environ.get("CI") == "true" else pytest.skip
    if os.geteuid() != 0:
        unable("needs root to mount a small tmpfs (a full or read-only disk cannot be made otherwise)")
    d = Path(tempfile.mkdtemp(prefix="auvtrack-tmpfs-"))
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(d)], capture_output=True, text=True)
    if r.returncode != 0:
        d.rmdir()
        unable(f"cannot mount a tmpfs here: {r.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", str(d)], check=False)
        d.rmdir()


def test_read_only_output_directory(tmp_path, run):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    probe = ro / "probe"
    try:
        probe.write_text("x")
        writable = True
        probe.unlink()
    except PermissionError:
        writable = False
    if not writable:  # an ordinary user: chmod is enough
        r = run("simulate", *FAST, "--out", str(ro / "run"))
        assert_one_line_exit_2(r, str(ro / "run"), "Permission denied")
        assert list(ro.iterdir()) == []
        return
    with tmpfs("ro,size=64k") as mnt:  # root ignores modes: a read-only mount
        r = run("simulate", *FAST, "--out", str(mnt / "run"))
        assert_one_line_exit_2(r, "Read-only file system")
        assert list(mnt.iterdir()) == []


def test_full_disk_leaves_nothing_partial(run):
    with tmpfs("size=32k") as mnt:  # report.html (~5 MB with plotly.js) does not fit
        out = mnt / "run"
        r = run("simulate", *FAST[:-1], "--out", str(out))
        assert_one_line_exit_2(r, "No space left on device")
        assert not out.exists() and list(mnt.iterdir()) == []


def test_non_utf8_scenario(tmp_path, repo_root, run):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes((repo_root / "examples" / "line.toml").read_bytes().replace(b'name = "', b'name = "\xe9'))
    out = tmp_path / "out"
    for cmd in (["simulate", str(bad), "--out", str(out)], ["plan", str(bad), "--out", str(tmp_path / "r.csv")]):
        r = run(*cmd)
        assert_one_line_exit_2(r, "not UTF-8")
    assert not out.exists() and not (tmp_path / "r.csv").exists()


def test_output_path_that_is_a_directory(tmp_path, run):
    (tmp_path / "d").mkdir()
    r = run("plan", "--builtin", "paper-helix", "--out", str(tmp_path / "d"))
    assert_one_line_exit_2(r, "is a directory")
    f = tmp_path / "file"
    f.write_text("keep")
    r = run("simulate", *FAST, "--out", str(f))
    assert_one_line_exit_2(r, "is a file")
    assert f.read_text() == "keep"


def test_negative_seed(tmp_path, run):
    for cmd in ("simulate", "reproduce"):
        r = run(
            cmd,
            "--out",
            str(tmp_path / cmd),
            "--seed",
            "-1",
            *(["--builtin", "paper-helix"] if cmd == "simulate" else []),
        )
        assert_one_line_exit_2(r, "--seed")
        assert not (tmp_path / cmd).exists()


@pytest.mark.parametrize(
    "cmd", [["simulate", "--builtin", "paper-helix"], ["reproduce"], ["plan", "--builtin", "paper-helix"]]
)
def test_memory_is_refused_before_allocating(tmp_path, cmd, run):
    """--duration 1e9 asked numpy for ~150 GiB; now the estimate is refused with the number and the fix."""
    out = tmp_path / ("ref.csv" if cmd[0] == "plan" else "out")
    r = run(*cmd, "--duration", "1e9", "--out", str(out))
    assert_one_line_exit_2(r, "GiB", "--dt")
    # the number: 1e9 s / dt samples x channels x 8 B, in GiB
    assert "e+0" in r.stderr and not out.exists()


def test_existing_out_is_refused_then_replaced_with_force(tmp_path, run):
    out = tmp_path / "run"
    assert run("simulate", *FAST, "--out", str(out)).returncode == 0
    first = json.loads((out / MARKER).read_text())["files"]
    assert "corrected/summary.json" in first and "report.html" in first
    (out / "notes.txt").write_text("mine")  # a user's own file
    r = run("simulate", *FAST, "--out", str(out), "--controller", "printed")
    assert_one_line_exit_2(r, "not empty", "--force")
    assert (out / "corrected" / "summary.json").exists() and not (out / "printed").exists()
    r = run("simulate", *FAST, "--out", str(out), "--controller", "printed", "--force")
    assert r.returncode in (0, 1), r.stderr
    assert not (out / "corrected").exists()  # the earlier run's files are gone ...
    assert (out / "notes.txt").read_text() == "mine"  # ... the user's are not
    files = json.loads((out / MARKER).read_text())["files"]
    assert "printed/summary.json" in files and not any(f.startswith("corrected/") for f in files)
    assert "notes.txt" not in files  # the marker lists what auvtrack wrote, only
    # and the report shows only what this run wrote
    from auvtrack.presentation.report import load_run

    assert [v.name for v in load_run(out)] == ["printed"]


def test_force_does_not_clear_a_directory_auvtrack_did_not_write(tmp_path, run):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("keep")
    r = run("simulate", *FAST, "--out", str(out), "--force")
    assert_one_line_exit_2(r, "not written by auvtrack")
    assert (out / "thesis.tex").read_text() == "keep" and len(list(out.iterdir())) == 1


def test_force_does_not_follow_a_symlinked_subdirectory(tmp_path, run):
    out = tmp_path / "run"
    assert run("simulate", *FAST, "--out", str(out)).returncode == 0
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "summary.json").write_text("{}")
    (elsewhere / "timeseries.csv").write_text("t\n")
    (out / "linked").symlink_to(elsewhere, target_is_directory=True)
    marker = json.loads((out / MARKER).read_text())
    marker["files"].append("linked/summary.json")  # even if the marker names a file behind the link
    (out / MARKER).write_text(json.dumps(marker))
    from auvtrack.presentation.report import load_run

    assert [v.name for v in load_run(out)] == ["corrected"]
    assert run("simulate", *FAST, "--out", str(out), "--force").returncode == 0
    assert (elsewhere / "summary.json").read_text() == "{}"


def test_output_equal_to_an_input_is_refused(tmp_path, run):
    out = tmp_path / "run"
    assert run("simulate", *FAST, "--out", str(out)).returncode == 0
    ts = out / "corrected" / "timeseries.parquet"
    before = ts.read_bytes()
    assert_one_line_exit_2(run("report", str(out), "-o", str(ts)), "input")
    assert ts.read_bytes() == before
    ref = tmp_path / "ref.csv"
    assert run("plan", "--builtin", "paper-helix", "--out", str(ref), "--duration", "2").returncode == 0
    before = ref.read_bytes()
    assert_one_line_exit_2(run("model", "--plant", "paper", "--states", str(ref), "--out", str(ref)), "input")
    assert ref.read_bytes() == before

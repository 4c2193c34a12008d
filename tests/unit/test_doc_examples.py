"""Every code example runs: the fenced ``python`` blocks of README.md and docs/*.md (docs/tutorial.md has
its own test with its claims, tests/unit/test_tutorial.py), the package docstring's example, and the
doctests of the modules that carry them."""

from __future__ import annotations

import doctest
import importlib
import re
import shutil
import textwrap
from pathlib import Path

import pytest

from auvtrack.presentation.cli import main

DOCTEST_MODULES = [
    "auvtrack.control.names",
    "auvtrack.simulation.guards",
    "auvtrack.simulation.memory",
    "auvtrack.simulation.options",
    "auvtrack.simulation.plants",
    "auvtrack.presentation.result_plot",
]


def _blocks(path):
    return re.findall(r"^```python\n(.*?)^```", path.read_text(encoding="utf-8"), flags=re.S | re.M)


def _documents(repo_root):
    docs = [repo_root / "README.md", *sorted((repo_root / "docs").glob("*.md"))]
    return [p for p in docs if p.name != "tutorial.md" and _blocks(p)]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory, tiny_campaign_spec):
    """The directories the examples read: a run in results/ and a campaign in runs/paper."""
    root = tmp_path_factory.mktemp("examples")
    # the examples name scenario files as a user in the repository root does (examples/*.toml)
    shutil.copytree(Path(__file__).resolve().parents[2] / "examples", root / "examples")
    for argv in (
        [
            "simulate",
            "--builtin",
            "paper-helix",
            "--duration",
            "5",
            "--out",
            str(root / "results"),
            "--no-figures",
            "-q",
        ],
        [
            "campaign",
            str(tiny_campaign_spec(root, runs=2, duration=2.0)),
            "--out",
            str(root / "runs" / "paper"),
            "--workers",
            "0",
            "-q",
            "--no-figures",
        ],
    ):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 0, argv
    return root


def test_there_are_examples_to_run(repo_root):
    assert len(_documents(repo_root)) >= 2


def test_markdown_python_blocks_run(repo_root, workdir, monkeypatch):
    monkeypatch.chdir(workdir)
    ran = 0
    for doc in _documents(repo_root):
        ns: dict = {}
        for i, block in enumerate(_blocks(doc)):
            exec(compile(block, f"{doc.name} python block {i + 1}", "exec"), ns)
            ran += 1
    assert ran >= 4


def test_package_docstring_example_runs_and_plot_returns_the_figure():
    import matplotlib.figure

    import auvtrack

    code = textwrap.dedent(auvtrack.__doc__.split("::", 1)[1].split("\n\n", 2)[1])
    ns: dict = {}
    assert code.count("duration=300.0") == 2
    # the example as written, on a 20 s horizon (what is asserted does not depend on the length; 300 s of
    # RK4 and a 30000-point figure cost ~25 s)
    code = code.replace("duration=300.0", "duration=20.0")
    exec(
        compile(
            code.replace("res.to_dataframe(); res.plot()", "frame = res.to_dataframe(); fig = res.plot()"),
            "auvtrack/__init__.py docstring",
            "exec",
        ),
        ns,
    )
    assert ns["res"].ok and ns["res"].t[-1] == pytest.approx(20.0)
    assert isinstance(ns["fig"], matplotlib.figure.Figure) and len(ns["fig"].axes) == 6
    assert list(ns["frame"].columns[:2]) == ["t", "x"]


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_module_doctests(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0, result


def test_readme_example_commands_each_write_to_their_own_output(repo_root):
    """The README's commands must not overwrite one another (`reproduce --out results --plant full`
    silently replaced the quick start's results)."""
    text = (repo_root / "README.md").read_text(encoding="utf-8")
    outs = []
    for line in text.splitlines():
        line = line.split("#", 1)[0]
        if re.search(r"\bauvtrack (plan|simulate|reproduce|campaign|model)\b", line) and "--out" in line:
            outs.append(line.split("--out", 1)[1].split()[0].rstrip("/"))
    assert len(outs) >= 5
    assert len(set(outs)) == len(outs), outs

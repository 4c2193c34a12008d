"""The tutorial's Python code runs as written (docs/tutorial.md), and what it claims holds."""

import re

import numpy as np


def test_tutorial_python_blocks_run(repo_root, tmp_path, monkeypatch):
    text = (repo_root / "docs" / "tutorial.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 2
    (tmp_path / "examples").mkdir()
    (tmp_path / "examples" / "campaign-paper.toml").write_text(
        (repo_root / "examples" / "campaign-paper.toml").read_text()
    )
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    for block in blocks:
        exec(compile(block, "docs/tutorial.md", "exec"), ns)
    # claims the tutorial makes in its comments
    assert ns["reference"].state.shape == (12001, 12)
    assert ns["result"].ok
    assert np.linalg.norm(ns["errors"][-1, 6:9]) < 1e-3
    assert list(ns["frame"].columns[:2]) == ["t", "x"]
    ctrl = ns["outcome"].summary["controllers"]
    med = {k: c["distributions"]["final_position_error_m"]["all_runs"]["median"] for k, c in ctrl.items()}
    assert med["printed"] > 10.0
    assert med["corrected"] < 0.01 and med["pid-los"] < 0.1
    assert ctrl["corrected"]["runs_ok"] == ctrl["pid-los"]["runs_ok"] == 40

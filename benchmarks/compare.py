"""Compare two source trees on the benchmarks, interleaved, as ratios (new / old) of medians.

    python benchmarks/compare.py --old /path/to/old/checkout --new . [--rounds 3]

The box is shared, so absolute rates drift; running old and new alternately (old, new, old, new, ...)
and comparing medians of the same run cancels most of the drift.  Each tree runs its *own*
benchmark scripts (``<tree>/benchmarks/*.py``) against its own ``src`` (``PYTHONPATH``), so a
changed API is benchmarked with the script that belongs to it, and with its own numba cache
(``<tree>/.numba_cache`` when that directory exists).  Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

# benchmark script, its arguments, and the figures (JSON paths) to compare (higher is better)
BENCHMARKS = {
    "step_rate": (["--json", "--repeats", "5"], ["single_steps_per_s", "batch_steps_per_s"]),
    "closed_loop": (["--json", "--repeats", "5", "--numpy-duration", "0.5"], ["closed_loop_steps_per_s"]),
    "campaign_rate": (["--json", "--runs", "100", "--skip-loop"], ["dask.runs_per_min"]),
}
# figures kept from whichever tree reports them (medians per tree; no ratio when only one tree has them)
EXTRA = ["full_constrained_steps_per_s", "full_constrained_kernel_steps_per_s", "load_average_1min"]


def _get(d: dict, path: str) -> float:
    for key in path.split("."):
        d = d[key]
    return float(d)  # type: ignore[arg-type]


def _run(tree: Path, name: str, args: list[str]) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    if (tree / ".numba_cache").is_dir():  # the tree's own kernel cache (no cache races between trees)
        env["NUMBA_CACHE_DIR"] = str(tree / ".numba_cache")
    out = subprocess.run(
        [sys.executable, str(tree / "benchmarks" / f"{name}.py"), *args],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return json.loads(out[out.index("{") :])


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, required=True)
    ap.add_argument("--new", type=Path, default=Path("."))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", nargs="*", default=list(BENCHMARKS))
    a = ap.parse_args(argv)
    old, new = a.old.resolve(), a.new.resolve()
    result: dict = {"old": str(old), "new": str(new), "rounds": a.rounds, "benchmarks": {}}
    for name in a.only:
        args, keys = BENCHMARKS[name]
        for tree in (old, new):  # warm-up: compile or load each tree's cache
            _run(tree, name, args)
        samples: dict[str, dict[str, list[float]]] = {"old": {k: [] for k in keys}, "new": {k: [] for k in keys}}
        extra: dict[str, dict[str, list[float]]] = {}
        for _ in range(a.rounds):
            for label, tree in (("old", old), ("new", new)):
                res = _run(tree, name, args)
                for k in keys:
                    samples[label][k].append(_get(res, k))
                for k in EXTRA:
                    if k in res:
                        extra.setdefault(label, {}).setdefault(k, []).append(float(res[k]))
        result["benchmarks"][name] = {
            k: {
                "old_median": statistics.median(samples["old"][k]),
                "new_median": statistics.median(samples["new"][k]),
                "ratio_new_over_old": statistics.median(samples["new"][k]) / statistics.median(samples["old"][k]),
                "old": samples["old"][k],
                "new": samples["new"][k],
            }
            for k in keys
        }
        for label, figures in extra.items():
            for k, v in figures.items():
                result["benchmarks"][name][f"{label}_{k}"] = {"median": statistics.median(v), "samples": v}
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()

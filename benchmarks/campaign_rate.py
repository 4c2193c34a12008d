"""Campaign throughput: paper scenarios (helix, 300 s, dt = 0.01 s) per minute on this machine,
with Dask (LocalCluster, single-threaded worker processes) against a plain one-process loop
(``workers=0``, the same batches in this process with NUMBA_NUM_THREADS=1), in the same run.

Every figure includes everything a user waits for: planning the reference, Dask start-up and the
workers' kernel warm-up, the simulations, the Parquet writes and the summary.  The two result
sets are checked to be identical.

    python benchmarks/campaign_rate.py --runs 1000 --workers 2 --json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # the plain loop: one process, one thread

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default=str(REPO / "examples" / "campaign-paper.toml"))
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--batch-size", type=int, default=None)
    ap.add_argument("--skip-loop", action="store_true", help="only the Dask figure")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)

    import pandas as pd

    from auvtrack.campaign import CampaignStore, load_campaign_spec, run_campaign

    spec = load_campaign_spec(args.spec).with_overrides(runs=args.runs)
    out: dict = dict(
        benchmark="campaign_rate",
        spec=Path(args.spec).name,
        runs=spec.runs,
        controllers=[c.name for c in spec.controllers],
        duration_s=spec.duration_s,
        dt_s=spec.dt_s,
        steps_per_run=spec.n_steps,
        cpu_count=os.cpu_count(),
        python=platform.python_version(),
        machine=platform.machine(),
    )
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        dask = run_campaign(spec, Path(tmp) / "dask", workers=args.workers, batch_size=args.batch_size)
        wall = time.perf_counter() - t0
        out["dask"] = dict(
            workers=args.workers,
            wall_s=wall,
            setup_s=dask.setup_time_s,
            runs_per_min=60.0 * spec.runs / wall,
            runs_ok={n: c["runs_ok"] for n, c in dask.summary["controllers"].items()},
        )
        if not args.skip_loop:
            t0 = time.perf_counter()
            loop = run_campaign(spec, Path(tmp) / "loop", workers=0, batch_size=args.batch_size)
            wall = time.perf_counter() - t0
            out["plain_loop"] = dict(
                numba_threads=int(os.environ["NUMBA_NUM_THREADS"]),
                wall_s=wall,
                setup_s=loop.setup_time_s,
                runs_per_min=60.0 * spec.runs / wall,
            )
            out["speedup"] = out["plain_loop"]["wall_s"] / out["dask"]["wall_s"]
            a = (
                CampaignStore(Path(tmp) / "dask")
                .read_results()
                .sort_values(["run_id", "controller"])
                .reset_index(drop=True)
            )
            b = (
                CampaignStore(Path(tmp) / "loop")
                .read_results()
                .sort_values(["run_id", "controller"])
                .reset_index(drop=True)
            )
            pd.testing.assert_frame_equal(a, b, check_exact=True)
            out["identical_results"] = True
    out["target"] = "1000 runs in < 120 s on 2 cores, Dask start-up included"
    d = out["dask"]
    d["extrapolated_1000_runs_s"] = d["setup_s"] + (d["wall_s"] - d["setup_s"]) * 1000.0 / spec.runs
    out["meets_target"] = d["extrapolated_1000_runs_s"] < 120.0
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        d = out["dask"]
        print(f"{spec.runs} runs x {len(spec.controllers)} controllers, {spec.duration_s:g} s at dt {spec.dt_s:g} s")
        print(
            f"  dask ({d['workers']} workers): {d['wall_s']:.1f} s ({d['setup_s']:.1f} s set-up), "
            f"{d['runs_per_min']:.0f} runs/min"
        )
        if "plain_loop" in out:
            p = out["plain_loop"]
            print(
                f"  plain loop (1 process, {p['numba_threads']} thread): {p['wall_s']:.1f} s, "
                f"{p['runs_per_min']:.0f} runs/min; speed-up {out['speedup']:.2f}; identical results"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

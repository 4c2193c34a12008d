"""The campaign engine: batches of runs on Dask (``dask.distributed``) or in a plain loop.

* ``workers=N`` (N >= 1): a ``LocalCluster`` of N single-threaded worker
  processes bound to 127.0.0.1 (no dashboard), each with ``NUMBA_NUM_THREADS=1`` so the batch
  kernel's ``prange`` runs serially inside a worker (no oversubscription); each worker loads
  the compiled kernels once before the first task.
* ``scheduler="tcp://host:port"``: an existing Dask scheduler (its workers must have auvtrack).
* ``workers=0``: no Dask, the same batches in this process (the "plain loop").

Results do not depend on any of this: each run is a pure function of the spec and its index
(``._sampling``), and a batch only groups independent runs.  The client writes one Parquet
file per finished batch (atomically), so an interrupted campaign resumes where it stopped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ._run import plan_references, simulate_runs, warm_up
from ._sampling import run_seed
from ._spec import CampaignSpec
from ._store import CampaignStore
from ._summary import summarize, summary_markdown

__all__ = ["run_campaign", "CampaignOutcome", "Progress", "default_batch_size", "finish_campaign"]

MAX_BATCH = 50


@dataclass(frozen=True, slots=True, kw_only=True)
class Progress:
    """Reported after every finished batch."""

    runs_done: int        # sampled runs finished (this session and earlier ones)
    runs_total: int
    failures: int         # runs of the primary controller that did not end ok (this session)
    runs_this_session: int
    elapsed_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class CampaignOutcome:
    summary: dict[str, Any]
    runs_simulated: int   # this session
    runs_resumed: int     # found finished in DIR
    wall_time_s: float
    setup_time_s: float   # planning + cluster start + warm-up


def default_batch_size(n_runs: int, n_workers: int) -> int:
    """About four batches per worker, at most 50 runs each (small files, frequent progress)."""
    return max(1, min(MAX_BATCH, math.ceil(n_runs / max(1, 4 * n_workers))))


def _batches(indices: list[int], size: int) -> list[list[int]]:
    return [indices[i:i + size] for i in range(0, len(indices), size)]


def _start_dask(workers: int, scheduler: str | None):
    import logging
    from dask.distributed import Client, LocalCluster
    if scheduler is not None:
        return None, Client(scheduler, timeout="20s")
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=logging.ERROR,
                           env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                                "OPENBLAS_NUM_THREADS": "1"})
    return cluster, Client(cluster)


def run_campaign(spec: CampaignSpec, out: str | Path, *, workers: int = 2, scheduler: str | None = None,
                 batch_size: int | None = None, progress: Callable[[Progress], None] | None = None) -> CampaignOutcome:
    """Run (or resume) a campaign into directory ``out``; returns the summary.

    Parameters
    ----------
    spec : CampaignSpec
    out : path  the campaign directory (created; an existing one of the same spec is resumed)
    workers : int  Dask worker processes on this machine (0: plain loop in this process)
    scheduler : str, optional  address of an existing Dask scheduler (then ``workers`` is ignored)
    batch_size : int, optional  runs per task (default ``default_batch_size()``)
    progress : callable, optional  called with a ``Progress`` after every stored batch;
        an exception it raises (e.g. KeyboardInterrupt) stops the campaign, keeping what is stored.

    Raises
    ------
    ConfigError  the directory holds another campaign, or bad options.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ConfigError(f"--workers must be an integer >= 0 (0 = no Dask), got {workers!r}")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ConfigError(f"--batch-size must be an integer >= 1, got {batch_size!r}")
    t0 = time.perf_counter()
    store = CampaignStore(out)
    seeds = [run_seed(spec.master_seed, i) for i in range(spec.runs)] if spec.runs <= 100_000 else []
    manifest = store.open(spec, seeds)
    done = store.done_run_ids()
    stray = [i for i in done if not 0 <= i < spec.runs]
    if stray:
        raise ConfigError(f"{out}: result files hold run {stray[0]}, outside this spec's {spec.runs} runs")
    missing = [i for i in range(spec.runs) if i not in done]
    n_workers = workers if scheduler is None else 1
    size = batch_size or default_batch_size(len(missing), max(1, n_workers))
    batches = _batches(missing, size)
    primary = spec.controllers[0].name
    simulated = 0
    failures = 0
    setup = 0.0

    def stored(rows):
        nonlocal simulated, failures
        store.write_batch(rows)
        ids = {r["run_id"] for r in rows}
        simulated += len(ids)
        failures += sum(1 for r in rows if r["controller"] == primary and r["status"] != "ok")
        if progress is not None:
            progress(Progress(runs_done=len(done) + simulated, runs_total=spec.runs, failures=failures,
                              runs_this_session=simulated, elapsed_s=time.perf_counter() - t0))

    if batches:
        references = plan_references(spec)
        if scheduler is None and workers == 0:
            warm_up()
            setup = time.perf_counter() - t0
            for b in batches:
                stored(simulate_runs(spec, b, references))
        else:
            cluster, client = _start_dask(workers, scheduler)
            try:
                from dask.distributed import as_completed
                client.run(warm_up)
                refs = client.scatter(references, broadcast=True)
                setup = time.perf_counter() - t0
                futures = [client.submit(simulate_runs, spec, b, refs, pure=False) for b in batches]
                try:
                    for fut in as_completed(futures):
                        stored(fut.result())
                finally:
                    for f in futures:
                        f.cancel()
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    if progress is not None and not batches:
        progress(Progress(runs_done=len(done), runs_total=spec.runs, failures=0, runs_this_session=0,
                          elapsed_s=time.perf_counter() - t0))
    summary = finish_campaign(spec, store, manifest)
    return CampaignOutcome(summary=summary, runs_simulated=simulated, runs_resumed=len(done),
                           wall_time_s=time.perf_counter() - t0, setup_time_s=setup)


def finish_campaign(spec: CampaignSpec, store: CampaignStore, manifest: dict | None = None) -> dict[str, Any]:
    """Read every result file and write ``summary.json`` and ``summary.md``; returns the summary."""
    df = store.read_results()
    ids = df.loc[df["controller"] == spec.controllers[0].name, "run_id"]
    if ids.duplicated().any():
        raise ConfigError(f"{store.root}: run {int(ids[ids.duplicated()].iloc[0])} is stored twice")
    summary = summarize(spec, df, manifest=manifest or store.read_manifest())
    store.write_json("summary.json", summary)
    store.write_text("summary.md", summary_markdown(summary))
    return summary

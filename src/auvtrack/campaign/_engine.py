"""The campaign engine: batches of runs on Dask (``dask.distributed``) or in a plain loop.

* ``workers=N`` (N >= 1): a ``LocalCluster`` of N single-threaded worker
  processes bound to 127.0.0.1 on random ports, over TLS with a fresh temporary key
  (``Security.temporary()``: a client without that key is refused), no HTTP routes unless
  ``dashboard``, Dask's local directory inside the campaign directory, each with ``NUMBA_NUM_THREADS=1`` so the batch
  kernel's ``prange`` runs serially inside a worker (no oversubscription); each worker loads
  the compiled kernels once before the first task.
* ``scheduler="tls://host:port"`` with a security file, or ``tcp://host:port`` (unauthenticated):
  an existing Dask scheduler (its workers must have auvtrack).
* ``workers=0``: no Dask, the same batches in this process (the "plain loop").

Results do not depend on any of this: each run is a pure function of the spec and its index
(``._sampling``), and a batch only groups independent runs.  The client writes one Parquet
file per finished batch (atomically), so an interrupted campaign resumes where it stopped.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ._run import load_controller_gains, plan_references, simulate_runs, warm_up
from ._sampling import run_seed
from ._spec import CampaignSpec
from ._store import CampaignStore
from ._summary import summarize, summary_markdown

__all__ = [
    "run_campaign",
    "CampaignOutcome",
    "Progress",
    "default_batch_size",
    "finish_campaign",
    "memory_estimate",
    "check_memory",
    "load_security",
    "DASK_DIR",
]

MAX_BATCH = 50


@dataclass(frozen=True, slots=True, kw_only=True)
class Progress:
    """Reported after every finished batch."""

    runs_done: int  # sampled runs finished (this session and earlier ones)
    runs_total: int
    failures: int  # runs of the primary controller that did not end ok (this session)
    runs_this_session: int
    elapsed_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class CampaignOutcome:
    summary: dict[str, Any]
    runs_simulated: int  # this session
    runs_resumed: int  # found finished in DIR
    wall_time_s: float
    setup_time_s: float  # planning + cluster start + warm-up


def default_batch_size(n_runs: int, n_workers: int) -> int:
    """About four batches per worker, at most 50 runs each (small files, frequent progress)."""
    return max(1, min(MAX_BATCH, math.ceil(n_runs / max(1, 4 * n_workers))))


def _batches(indices: list[int], size: int) -> list[list[int]]:
    return [indices[i : i + size] for i in range(0, len(indices), size)]


DASK_DIR = ".dask"
"""Dask's local directory (worker scratch space), inside the campaign directory; removed at the end."""

# Memory model of a campaign, in float64 channels per simulation step (measured with tracemalloc on the
# paper helix, docs/campaigns.md): planning one reference peaks at ~260 channels per step; a planned
# reference is held as ~50; each process that simulates holds the references again (25) plus the
# batch kernel's copies (24), and ~12 channels per run of a batch (the reference of every run on the
# full grid) plus 21 stored channels per run and stored sample (states, inputs, commands, V3), twice.
PLAN_CHANNELS, HELD_REF_CHANNELS, WORKER_REF_CHANNELS, RUN_CHANNELS, STORED_CHANNELS = 260, 50, 49, 12, 42


def memory_estimate(spec: CampaignSpec, *, processes: int, batch_size: int, n_references: int) -> int:
    """Bytes a campaign holds at once: samples x channels x 8 bytes x what is held together.

    ``processes`` simulating processes (Dask workers, or 1 for the plain loop) each hold every
    reference and one batch of ``batch_size`` runs; the client plans one reference at a time and
    keeps all of them.
    """
    n1 = spec.n_steps + 1
    m = spec.n_steps // spec.save_every + 1
    client = 8 * n1 * (PLAN_CHANNELS + HELD_REF_CHANNELS * n_references)
    worker = 8 * (n1 * WORKER_REF_CHANNELS * n_references + batch_size * (n1 * RUN_CHANNELS + m * STORED_CHANNELS))
    return int(client + max(1, processes) * worker)


def available_memory() -> int | None:
    """MemAvailable of /proc/meminfo [bytes], else the physical memory, else None."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    try:
        import os

        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(spec: CampaignSpec, *, processes: int, batch_size: int, available: int | None = None) -> int:
    """Refuse (ConfigError, with the numbers and the fix) a campaign that would not fit in memory."""
    from ._sampling import reference_grid

    need = memory_estimate(spec, processes=processes, batch_size=batch_size, n_references=len(reference_grid(spec)))
    have = available_memory() if available is None else available
    if have is not None and need > have:
        gib = 1024**3
        raise ConfigError(
            f"this campaign needs about {need / gib:.1f} GiB of memory ({spec.n_steps + 1} steps of dt_s = "
            f"{spec.dt_s:g} s, {len(reference_grid(spec))} reference(s), {max(1, processes)} process(es) with "
            f"batches of {batch_size} runs) but {have / gib:.1f} GiB is available; use a longer dt_s, a shorter "
            "duration, fewer trajectory choices, fewer --workers or a smaller --batch-size"
        )
    return need


def _parse_scheduler(address: str) -> tuple[str, str, int]:
    from urllib.parse import urlsplit

    bad = ConfigError(
        f"--scheduler {address!r} is not a Dask scheduler address; expected tls://HOST:PORT "
        "(with --security FILE) or tcp://HOST:PORT"
    )
    try:
        u = urlsplit(address)
        port = u.port
    except ValueError:
        raise bad from None
    if (
        u.scheme not in ("tcp", "tls")
        or not u.hostname
        or port is None
        or not 0 < port < 65536
        or u.path not in ("", "/")
        or u.query
        or u.fragment
    ):
        raise bad
    return u.scheme, u.hostname, port


def load_security(path: str | Path):
    """A ``distributed.security.Security`` from a TOML security file (docs/campaigns.md).

    ``[tls]`` with ``ca_file``, ``cert`` and optionally ``key`` (PEM paths, relative to the file):
    the CA that signed the scheduler's certificate, and this client's certificate and key.
    """
    from distributed.security import Security

    from ..config import TableReader, read_toml

    path = Path(path)
    t = TableReader(read_toml(path), str(path)).table("tls")
    files = {}
    for key in ("ca_file", "cert", "key"):
        v = t.str(key, None if key == "key" else ...)
        if v is None:
            continue
        f = path.resolve().parent / v
        if not f.is_file():
            raise ConfigError(f"{path} [tls]: key '{key}' = {v!r}: file not found")
        files[key] = str(f)
    t.finish()
    return Security(
        tls_ca_file=files["ca_file"],
        tls_client_cert=files["cert"],
        tls_client_key=files.get("key"),
        require_encryption=True,
    )


def _connect(scheduler: str, security_file: str | Path | None):
    import socket

    from dask.distributed import Client

    scheme, host, port = _parse_scheduler(scheduler)
    if scheme == "tls" and security_file is None:
        raise ConfigError(f"--scheduler {scheduler}: a tls:// scheduler needs --security FILE (docs/campaigns.md)")
    if scheme == "tcp" and security_file is not None:
        raise ConfigError(f"--scheduler {scheduler}: --security needs a tls:// address")
    security = load_security(security_file) if security_file is not None else None
    try:
        socket.create_connection((host, port), timeout=5.0).close()
    except OSError as exc:
        raise ConfigError(
            f"cannot reach the Dask scheduler at {scheduler} ({exc.strerror or exc}); "
            "check the address and that the scheduler runs"
        ) from None
    try:
        return Client(scheduler, security=security, timeout="10s")
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ConfigError(
            f"cannot connect to the Dask scheduler at {scheduler} ({type(exc).__name__}: {exc}); "
            "check the address and the --security file"
        ) from None


def _start_dask(workers: int, local_dir: Path, dashboard: bool):
    """A LocalCluster with TLS (a fresh temporary key: a client without it is refused), random ports on
    127.0.0.1, no HTTP routes unless ``dashboard``; Dask's local directory is ``local_dir``."""
    import logging
    import warnings

    import dask
    from dask.distributed import Client, LocalCluster
    from distributed.security import Security

    security = Security.temporary()
    cfg = {"distributed.worker.http.routes": [], "temporary-directory": str(local_dir)}
    if not dashboard:
        cfg["distributed.scheduler.http.routes"] = []
    with dask.config.set(cfg), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            protocol="tls",
            security=security,
            scheduler_port=0,
            dashboard_address="127.0.0.1:0",
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
            local_directory=str(local_dir),
            env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
        )
        try:
            client = Client(cluster, security=security)
        except BaseException:
            cluster.close()
            raise
    return cluster, client


def run_campaign(
    spec: CampaignSpec,
    out: str | Path,
    *,
    workers: int = 2,
    scheduler: str | None = None,
    security: str | Path | None = None,
    dashboard: bool = False,
    batch_size: int | None = None,
    progress: Callable[[Progress], None] | None = None,
    notice: Callable[[str], None] | None = None,
) -> CampaignOutcome:
    """Run (or resume) a campaign into directory ``out``; returns the summary.

    The directory is locked for the whole call (a second campaign on it is refused at once).
    The manifest is written only once the references are planned, the gains loaded and the
    scheduler connected: a campaign that fails to start leaves nothing that would block the
    fixed spec (a directory it created is removed again).

    Parameters: spec (CampaignSpec);
    out : path  the campaign directory (created; an existing one of the same spec is resumed)
    workers : int  Dask worker processes on this machine (0: plain loop in this process)
    scheduler : str, optional  address of an existing Dask scheduler (then ``workers`` is ignored)
    security : path, optional  TLS security file for ``scheduler`` (``load_security``)
    dashboard : bool  serve the Dask dashboard of the local cluster (127.0.0.1, a random port)
    batch_size : int, optional  runs per task (default ``default_batch_size()``)
    progress : callable, optional  called with a ``Progress`` after every stored batch;
        an exception it raises (e.g. KeyboardInterrupt) stops the campaign, keeping what is stored.
    notice : callable, optional  called with one line for events the user should know of
        (a result file quarantined, the dashboard address).

    Raises ConfigError: the directory is locked or holds another campaign, bad options, not enough
    memory, an unreachable scheduler.
    """
    _check_options(workers, batch_size, scheduler, security)
    say = notice or (lambda line: None)
    t0, out = time.perf_counter(), Path(out)
    created, store, local_dir, session = not out.exists(), CampaignStore(out), out / DASK_DIR, None
    store.lock()
    try:
        store.check(spec)
        for old, new in store.quarantine_unreadable():
            say(f"unreadable result file {old} moved to {new}; its runs are simulated again")
        session = _Session(spec, store, t0, progress)
        missing = [i for i in range(spec.runs) if i not in session.done]
        n_workers = workers if scheduler is None else 1
        size = batch_size or default_batch_size(len(missing), max(1, n_workers))
        batches = _batches(missing, size)
        if not batches:
            session.open()
            session.report(0)
        else:
            check_memory(spec, processes=n_workers, batch_size=min(size, len(missing)))
            references = plan_references(spec)
            for cs in spec.controllers:
                load_controller_gains(cs)  # a bad gains file fails here, before anything is written
            if scheduler is None and workers == 0:
                warm_up(spec)
                session.open()
                for b in batches:
                    session.stored(simulate_runs(spec, b, references))
            else:
                _run_dask(session, batches, references, workers, scheduler, security, dashboard, local_dir, say)
        summary = finish_campaign(spec, store, session.manifest)
    except BaseException:  # a failed start (no manifest yet) leaves nothing behind
        if (session is None or session.manifest is None) and created:
            shutil.rmtree(out, ignore_errors=True)
        raise
    finally:
        shutil.rmtree(local_dir, ignore_errors=True)
        store.unlock()
    return CampaignOutcome(
        summary=summary,
        runs_simulated=session.simulated,
        runs_resumed=len(session.done),
        wall_time_s=time.perf_counter() - t0,
        setup_time_s=session.setup,
    )


def _check_options(workers, batch_size, scheduler, security) -> None:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ConfigError(f"--workers must be an integer >= 0 (0 = no Dask), got {workers!r}")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ConfigError(f"--batch-size must be an integer >= 1, got {batch_size!r}")
    if scheduler is not None:
        _parse_scheduler(scheduler)
    elif security is not None:
        raise ConfigError("--security applies to --scheduler only (the local cluster makes its own key)")


class _Session:
    """One call of ``run_campaign`` on an opened store: runs found done, counters, progress reports."""

    def __init__(self, spec: CampaignSpec, store: CampaignStore, t0: float, progress) -> None:
        self.spec, self.store, self.t0, self.progress = spec, store, t0, progress
        self.done = store.done_run_ids()
        stray = [i for i in self.done if not 0 <= i < spec.runs]
        if stray:
            raise ConfigError(f"{store.root}: result files hold run {stray[0]}, outside this spec's {spec.runs} runs")
        self.primary = spec.controllers[0].name
        self.simulated = 0
        self.failures = 0
        self.setup = 0.0
        self.manifest: dict | None = None

    def open(self) -> None:
        """Write the manifest (the campaign has started); the time until now is the set-up time."""
        spec = self.spec
        seeds = [run_seed(spec.master_seed, i) for i in range(spec.runs)] if spec.runs <= 100_000 else []
        self.setup = time.perf_counter() - self.t0
        self.manifest = self.store.open(spec, seeds)

    def report(self, failures: int) -> None:
        if self.progress is not None:
            self.progress(
                Progress(
                    runs_done=len(self.done) + self.simulated,
                    runs_total=self.spec.runs,
                    failures=failures,
                    runs_this_session=self.simulated,
                    elapsed_s=time.perf_counter() - self.t0,
                )
            )

    def stored(self, rows) -> None:
        self.store.write_batch(rows)
        self.simulated += len({r["run_id"] for r in rows})
        self.failures += sum(1 for r in rows if r["controller"] == self.primary and r["status"] != "ok")
        self.report(self.failures)


def _run_dask(session: _Session, batches, references, workers, scheduler, security, dashboard, local_dir, say) -> None:
    """The batches as Dask tasks on a local cluster (``workers``) or an existing ``scheduler``."""
    if scheduler is None:
        local_dir.mkdir(exist_ok=True)
        cluster, client = _start_dask(workers, local_dir, dashboard)
    else:
        cluster, client = None, _connect(scheduler, security)
    try:
        from dask.distributed import as_completed

        if cluster is not None and dashboard:
            say(f"Dask dashboard: {cluster.dashboard_link}")
        client.run(warm_up, session.spec)
        # an empty dict cannot be scattered (path-following specs plan per run: no shared references)
        refs = client.scatter(references, broadcast=True) if references else references
        session.open()
        futures = [client.submit(simulate_runs, session.spec, b, refs, pure=False) for b in batches]
        try:
            for fut in as_completed(futures):
                session.stored(fut.result())
        finally:
            for f in futures:
                f.cancel()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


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

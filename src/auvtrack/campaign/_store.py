"""The campaign directory: manifest, one Parquet file per finished batch, summaries.

Layout::

    DIR/manifest.json              spec hash, spec text, package version, master seed, run seeds, sessions
    DIR/results/batch-<first>-<last>.parquet   one row per (run, controller), written atomically
    DIR/summary.json, DIR/summary.md           written at the end
    DIR/.lock                      exclusive lock (fcntl.flock) of the running campaign; holds its PID
    DIR/quarantine/                result files found unreadable on resume (their runs are simulated again)

Every file is written to a temporary file in the same directory, flushed, fsynced and renamed
(``os.replace``), so a killed process leaves either the whole file or none.
"""

from __future__ import annotations

import datetime as _dt
import io
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._io import atomic_write_bytes as write_atomic
from ..errors import ConfigError
from ._spec import CampaignSpec, package_version

if TYPE_CHECKING:
    from pandas import DataFrame

__all__ = ["CampaignStore", "write_atomic"]

MANIFEST = "manifest.json"
RESULTS = "results"
LOCK = ".lock"
QUARANTINE = "quarantine"
MAX_SEEDS_IN_MANIFEST = 100_000


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


class CampaignStore:
    """Read and write one campaign directory."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.results_dir = self.root / RESULTS
        self._lock_fd: int | None = None

    # ------------------------------------------------------------------ lock
    def lock(self) -> None:
        """Take the exclusive lock on the directory (``DIR/.lock``, ``fcntl.flock``), or fail at once.

        The lock file keeps the holder's PID.  The lock is released by ``unlock`` or when the
        process ends (however it ends: the kernel drops flock locks with the last descriptor).

        Raises
        ------
        ConfigError  another process holds the lock (its PID is named), or the directory cannot be created.
        """
        import fcntl

        if self._lock_fd is not None:
            return
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.root / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise ConfigError(
                f"{self.root}: cannot create the campaign directory or its lock file ({exc.strerror or exc})"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            try:
                holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            finally:
                os.close(fd)
            raise ConfigError(
                f"{self.root} is in use by another campaign (PID {holder}); wait for it to finish "
                "or use another --out directory"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._lock_fd = fd

    def unlock(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # closing the descriptor releases the flock lock
            self._lock_fd = None

    # ------------------------------------------------------------------ manifest
    @property
    def manifest_path(self) -> Path:
        return self.root / MANIFEST

    def read_manifest(self) -> dict[str, Any] | None:
        if not self.manifest_path.exists():
            return None
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise ConfigError(
                f"{self.manifest_path}: unreadable campaign manifest ({exc}); use a new --out directory"
            ) from None
        if not isinstance(data, dict) or "spec_hash" not in data:
            raise ConfigError(
                f"{self.manifest_path}: not a campaign manifest (expected a JSON object with "
                f"'spec_hash', got {type(data).__name__}); use a new --out directory"
            )
        return data

    def check(self, spec: CampaignSpec) -> dict[str, Any] | None:
        """Check, without writing anything, that ``spec`` may run here; returns the existing manifest or None."""
        h = spec.hash()
        old = self.read_manifest()
        if old is None:
            if self.results_dir.exists() and any(self.results_dir.glob("*.parquet")):
                raise ConfigError(f"{self.root} holds result files but no manifest.json; use an empty --out directory")
            return None
        if old.get("spec_hash") != h:
            raise ConfigError(
                f"{self.root} holds campaign '{old.get('spec_name')}' with spec hash "
                f"{str(old.get('spec_hash'))[:12]}, but this spec (with its --runs/--duration/--controller "
                f"overrides) hashes to {h[:12]}; a changed spec cannot resume there: use another --out directory "
                "or the original spec and options"
            )
        if old.get("package_version") != package_version():
            raise ConfigError(
                f"{self.root} was started with auvtrack {old.get('package_version')}, this is "
                f"{package_version()}: results would not be comparable; use another --out"
            )
        return old

    def open(self, spec: CampaignSpec, seeds: list[int]) -> dict[str, Any]:
        """Create the manifest, or add a session to the existing one of the same spec (resume).

        Called only once the campaign has started (references planned, gains loaded, scheduler
        connected), so a failed start leaves no manifest behind.
        """
        old = self.check(spec)
        h = spec.hash()
        if old is None:
            manifest = dict(
                format="auvtrack-campaign/1",
                spec_hash=h,
                spec_name=spec.name,
                spec=spec.canonical(),
                spec_text=spec.source_text,
                spec_dir=spec.base_dir,
                overrides=dict(spec.overrides),
                package_version=package_version(),
                master_seed=spec.master_seed,
                runs=spec.runs,
                seed_rule="seed_i = SeedSequence(master_seed, spawn_key=(i,)).generate_state(1, uint64)[0] >> 1",
                seeds=seeds if len(seeds) <= MAX_SEEDS_IN_MANIFEST else None,
                started_at=_now(),
                sessions=[_now()],
            )
        else:
            manifest = dict(old)
            manifest["sessions"] = list(old.get("sessions", [])) + [_now()]
        write_atomic(self.manifest_path, json.dumps(manifest, indent=1).encode())
        return manifest

    # ------------------------------------------------------------------ results
    def batch_files(self) -> list[Path]:
        if not self.results_dir.exists():
            return []
        return sorted(p for p in self.results_dir.glob("batch-*.parquet") if not p.name.startswith("."))

    @staticmethod
    def _read_table(p: Path):
        """The whole table of one batch file, or None if it cannot be read (truncated, corrupt)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(p)
            if "run_id" not in table.column_names or table.num_rows == 0:
                return None
            table.validate(full=True)
            return table
        except (OSError, ValueError, pa.ArrowException):
            return None

    def quarantine_unreadable(self) -> list[tuple[Path, Path]]:
        """Move every unreadable batch file to ``DIR/quarantine/``; returns (old, new) paths.

        Its runs are then missing, so a resumed campaign simulates them again (bit-identical).
        """
        moved = []
        for p in self.batch_files():
            if self._read_table(p) is not None:
                continue
            qdir = self.root / QUARANTINE
            qdir.mkdir(exist_ok=True)
            dest = qdir / p.name
            k = 1
            while dest.exists():
                dest = qdir / f"{p.name}.{k}"
                k += 1
            os.replace(p, dest)
            moved.append((p, dest))
        return moved

    def duplicated_run(self) -> int | None:
        """A run id stored in more than one result file (or twice for one controller), else None."""
        import pyarrow.parquet as pq

        seen: set[int] = set()
        for p in self.batch_files():
            try:
                t = pq.read_table(p, columns=["run_id", "controller"])
            except Exception:
                continue
            pairs = list(zip(t.column("run_id").to_pylist(), t.column("controller").to_pylist()))
            if len(set(pairs)) != len(pairs):
                return int(min(r for r, _ in pairs if pairs.count((r, _)) > 1))
            ids = {r for r, _ in pairs}
            if seen & ids:
                return int(min(seen & ids))
            seen |= ids
        return None

    def done_run_ids(self) -> set[int]:
        """Run ids present in the result files (each batch file holds all controllers of its runs)."""
        done: set[int] = set()
        for p in self.batch_files():
            table = self._read_table(p)
            if table is None:
                raise ConfigError(
                    f"{p}: unreadable result file; resume the campaign (it moves the file to "
                    f"{self.root / QUARANTINE} and simulates its runs again)"
                )
            ids = set(table.column("run_id").to_pylist())
            dup = done & ids
            if dup:
                raise ConfigError(
                    f"{self.root}: run {min(dup)} appears in more than one result file; the "
                    "directory was modified by hand"
                )
            done |= ids
        return done

    def write_batch(self, rows: list[dict[str, Any]]) -> Path:
        """One Parquet file for a finished batch (atomic)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        ids = [r["run_id"] for r in rows]
        path = self.results_dir / f"batch-{min(ids):07d}-{max(ids):07d}.parquet"
        if path.exists():
            raise ConfigError(f"{path} exists already: runs {min(ids)}..{max(ids)} would be stored twice")
        table = pa.Table.from_pylist(rows)
        buf = io.BytesIO()
        pq.write_table(table, buf)
        write_atomic(path, buf.getvalue())
        return path

    def read_results(self) -> DataFrame:
        """All rows as a pandas DataFrame sorted by (run_id, controller order of the files)."""
        import pandas as pd

        files = self.batch_files()
        if not files:
            raise ConfigError(f"{self.root}: no result files under {self.results_dir}")
        tables = []
        for p in files:
            t = self._read_table(p)
            if t is None:
                raise ConfigError(
                    f"{p}: unreadable result file; resume the campaign with the same command "
                    f"(it moves the file to {self.root / QUARANTINE} and simulates its runs again)"
                )
            tables.append(t.to_pandas())
        df = pd.concat(tables, ignore_index=True)
        return df.sort_values(["run_id"], kind="stable").reset_index(drop=True)

    def write_json(self, name: str, obj: Any) -> Path:
        path = self.root / name
        write_atomic(path, (json.dumps(obj, indent=1, allow_nan=False) + "\n").encode())
        return path

    def write_text(self, name: str, text: str) -> Path:
        path = self.root / name
        write_atomic(path, text.encode("utf-8"))
        return path

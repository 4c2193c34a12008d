"""The campaign directory: manifest, one Parquet file per finished batch, summaries.

Layout::

    DIR/manifest.json              spec hash, spec text, package version, master seed, run seeds, sessions
    DIR/results/batch-<first>-<last>.parquet   one row per (run, controller), written atomically
    DIR/summary.json, DIR/summary.md           written at the end

Every file is written to a temporary file in the same directory, flushed, fsynced and renamed
(``os.replace``), so a killed process leaves either the whole file or none.
"""

from __future__ import annotations

import datetime as _dt
import io
import json
from pathlib import Path
from typing import Any

from .._io import atomic_write_bytes as write_atomic
from ..errors import ConfigError
from ._spec import CampaignSpec, package_version

__all__ = ["CampaignStore", "write_atomic"]

MANIFEST = "manifest.json"
RESULTS = "results"
MAX_SEEDS_IN_MANIFEST = 100_000


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


class CampaignStore:
    """Read and write one campaign directory."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.results_dir = self.root / RESULTS

    # ------------------------------------------------------------------ manifest
    @property
    def manifest_path(self) -> Path:
        return self.root / MANIFEST

    def read_manifest(self) -> dict[str, Any] | None:
        if not self.manifest_path.exists():
            return None
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise ConfigError(f"{self.manifest_path}: unreadable campaign manifest ({exc}); "
                              "use a new --out directory") from None

    def open(self, spec: CampaignSpec, seeds: list[int]) -> dict[str, Any]:
        """Create the manifest, or check that the existing one is for the same spec (resume)."""
        h = spec.hash()
        old = self.read_manifest()
        if old is None:
            if self.results_dir.exists() and any(self.results_dir.glob("*.parquet")):
                raise ConfigError(f"{self.root} holds result files but no manifest.json; "
                                  "use an empty --out directory")
            manifest = dict(format="auvtrack-campaign/1", spec_hash=h, spec_name=spec.name, spec=spec.canonical(),
                            spec_text=spec.source_text, spec_dir=spec.base_dir,
                            overrides=dict(spec.overrides), package_version=package_version(),
                            master_seed=spec.master_seed, runs=spec.runs,
                            seed_rule="seed_i = SeedSequence(master_seed, spawn_key=(i,)).generate_state(1, uint64)[0] >> 1",
                            seeds=seeds if len(seeds) <= MAX_SEEDS_IN_MANIFEST else None,
                            started_at=_now(), sessions=[_now()])
        else:
            if old.get("spec_hash") != h:
                raise ConfigError(
                    f"{self.root} holds campaign '{old.get('spec_name')}' with spec hash "
                    f"{str(old.get('spec_hash'))[:12]}, but this spec (with its --runs/--duration overrides) "
                    f"hashes to {h[:12]}; a changed spec cannot resume there: use another --out directory "
                    "or the original spec and options")
            if old.get("package_version") != package_version():
                raise ConfigError(f"{self.root} was started with auvtrack {old.get('package_version')}, this is "
                                  f"{package_version()}: results would not be comparable; use another --out")
            manifest = dict(old)
            manifest["sessions"] = list(old.get("sessions", [])) + [_now()]
        write_atomic(self.manifest_path, json.dumps(manifest, indent=1).encode())
        return manifest

    # ------------------------------------------------------------------ results
    def batch_files(self) -> list[Path]:
        if not self.results_dir.exists():
            return []
        return sorted(p for p in self.results_dir.glob("batch-*.parquet") if not p.name.startswith("."))

    def done_run_ids(self) -> set[int]:
        """Run ids present in the result files (each batch file holds all controllers of its runs)."""
        import pyarrow.parquet as pq
        done: set[int] = set()
        for p in self.batch_files():
            ids = set(pq.read_table(p, columns=["run_id"]).column("run_id").to_pylist())
            dup = done & ids
            if dup:
                raise ConfigError(f"{self.root}: run {min(dup)} appears in more than one result file; the "
                                  "directory was modified by hand")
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

    def read_results(self):
        """All rows as a pandas DataFrame sorted by (run_id, controller order of the files)."""
        import pandas as pd
        import pyarrow.parquet as pq
        files = self.batch_files()
        if not files:
            raise ConfigError(f"{self.root}: no result files under {self.results_dir}")
        df = pd.concat([pq.read_table(p).to_pandas() for p in files], ignore_index=True)
        return df.sort_values(["run_id"], kind="stable").reset_index(drop=True)

    def write_json(self, name: str, obj: Any) -> Path:
        path = self.root / name
        write_atomic(path, (json.dumps(obj, indent=1, allow_nan=False) + "\n").encode())
        return path

    def write_text(self, name: str, text: str) -> Path:
        path = self.root / name
        write_atomic(path, text.encode("utf-8"))
        return path

"""Robustness campaigns: a strict TOML spec, seeded sampling, batches on Dask, a Parquet store
that survives interruption, and summaries with a PID/LOS baseline side by side.

See ``docs/campaigns.md``.  This is the only package that imports dask.
"""

from ._engine import CampaignOutcome, Progress, default_batch_size, finish_campaign, run_campaign
from ._run import SampledReference, build_run, plan_references, rerun, simulate_runs
from ._sampling import RunSample, run_seed, sample_run
from ._spec import CampaignSpec, ControllerSpec, Distribution, load_campaign_spec, spec_from_dict, spec_from_manifest
from ._store import CampaignStore
from ._summary import summarize, summary_markdown

__all__ = [
    "summarize",
    "summary_markdown",
    "CampaignSpec",
    "ControllerSpec",
    "Distribution",
    "load_campaign_spec",
    "spec_from_dict",
    "spec_from_manifest",
    "RunSample",
    "run_seed",
    "sample_run",
    "SampledReference",
    "plan_references",
    "build_run",
    "simulate_runs",
    "rerun",
    "run_campaign",
    "finish_campaign",
    "CampaignOutcome",
    "Progress",
    "default_batch_size",
    "CampaignStore",
]

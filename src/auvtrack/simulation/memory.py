"""Refuse, before allocating, a run that will not fit in memory: samples x channels x 8 bytes x runs.

>>> estimate_bytes(duration=300.0, dt=0.01, channels=10)
2400080
"""

from __future__ import annotations

import math
import os

from ..errors import ConfigError

__all__ = ["RUN_CHANNELS", "estimate_bytes", "available_bytes", "check_memory"]

RUN_CHANNELS = 128
"""float64 channels held per sample by one planned and simulated run with its output table: the reference
(state, state_dot, feedforward: 28), the run (x, u, u_cmd, V3, sampled reference and its derivative: 45) and
the written time series (~50 columns), rounded up."""


def estimate_bytes(
    *, duration: float, dt: float, channels: int = RUN_CHANNELS, runs: int = 1, decimate: int = 1
) -> int:
    """Bytes of ``runs`` runs of ``duration / dt + 1`` samples (every ``decimate``-th kept) of ``channels`` floats."""
    samples = math.floor(duration / dt / max(1, decimate)) + 1
    return int(samples) * int(channels) * 8 * int(runs)


def available_bytes() -> int:
    """Memory this process can take now: MemAvailable of /proc/meminfo, else physical memory."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - exotic platforms
        return 1 << 62


def _gib(b: float) -> str:
    return f"{b / 2**30:.3g} GiB"


def check_memory(
    *, duration: float, dt: float, channels: int = RUN_CHANNELS, runs: int = 1, decimate: int = 1, fraction: float = 0.8
) -> int:
    """Raise ConfigError, naming the estimate and the fix, when the run needs more than ``fraction`` of the
    available memory; return the estimate in bytes otherwise."""
    if not (math.isfinite(duration) and math.isfinite(dt) and duration > 0 and dt > 0):
        return 0  # the callers' own checks name the bad value
    need = estimate_bytes(duration=duration, dt=dt, channels=channels, runs=runs, decimate=decimate)
    have = available_bytes()
    if need > fraction * have:
        samples = need // (channels * 8 * runs)
        raise ConfigError(
            f"a {duration:g} s run at dt = {dt:g} s holds {samples:.3g} samples x {channels} channels x 8 B"
            f"{f' x {runs} runs' if runs > 1 else ''} = {_gib(need)}, more than the {_gib(fraction * have)} "
            f"this machine can give it; shorten --duration or use a longer --dt"
        )
    return need

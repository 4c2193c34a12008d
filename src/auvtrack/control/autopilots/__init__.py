"""Single-axis autopilots used by the path-following baseline (heading, pitch) and a reference model."""

from .ismc_heading import ismc_heading
from .pid_pitch import pid_pitch, pid_pitch_gains, pitch_integral_step
from .ref_model import ref_model

__all__ = ["ismc_heading", "pid_pitch", "pid_pitch_gains", "pitch_integral_step", "ref_model"]

"""Analysis: trims, closed-loop linearisation and eigenvalues, metrics, claims, Lyapunov checks.

The main entry points are re-exported here; each submodule (``reproduction``, ``claims``,
``linearize``, ``lyapunov``, ``lyapunov_local``, ``metrics``, ``trim``, ``full_plant``) documents
the rest.
"""

from .claims import CLAIM_IDS, compute_claims
from .full_plant import ABLATION_CASES, FullPlantCase, ablation_table
from .linearize import LinearisationResult, linearise
from .lyapunov import LyapunovCheck, check_lyapunov_bound
from .lyapunov_local import LocalLyapunov, local_lyapunov
from .metrics import saturation_fraction, settling_time, steady_value
from .reproduction import SECTION_IV_INITIAL_ERROR, TIMESERIES_COLUMNS, run_section_iv, section_iv_reference
from .trim import ScrewReference, steady_helix, straight_line

__all__ = [
    "run_section_iv",
    "section_iv_reference",
    "SECTION_IV_INITIAL_ERROR",
    "TIMESERIES_COLUMNS",
    "compute_claims",
    "CLAIM_IDS",
    "linearise",
    "LinearisationResult",
    "check_lyapunov_bound",
    "LyapunovCheck",
    "local_lyapunov",
    "LocalLyapunov",
    "settling_time",
    "saturation_fraction",
    "steady_value",
    "steady_helix",
    "straight_line",
    "ScrewReference",
    "ablation_table",
    "FullPlantCase",
    "ABLATION_CASES",
]

"""Regenerate the golden Section IV summaries in tests/regression/golden/.

    python tests/regression/regenerate.py

Run it only after a deliberate change of behaviour, and say why in the commit message: the
golden files pin what the faithful (`printed`) and `corrected` laws do on the paper's experiment.
"""

import json
from pathlib import Path

from auvtrack.analysis.reproduction import run_section_iv, section_iv_reference

GOLDEN = Path(__file__).with_name("golden")
KEYS = (
    "status",
    "t_end_s",
    "final_position_error_m",
    "max_position_error_m",
    "final_euler_error_deg",
    "rudder_saturated_fraction",
    "stern_saturated_fraction",
)


def golden_summaries() -> dict:
    ref = section_iv_reference("paper")
    out = {}
    for variant in ("printed", "corrected"):
        _, s = run_section_iv(variant, reference=ref)
        out[variant] = {k: s[k] for k in KEYS} | {"claims_holding": [c["claim"] for c in s["claims"] if c["holds"]]}
    return out


if __name__ == "__main__":
    GOLDEN.mkdir(exist_ok=True)
    (GOLDEN / "section_iv.json").write_text(json.dumps(golden_summaries(), indent=1) + "\n")

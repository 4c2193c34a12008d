"""The campaign HTML report renders in headless Chromium (``@pytest.mark.browser``): no console or
page errors, no network request, every plot drawn, screenshots not blank.  Same approach as
``test_report.py``; the campaign is built here with a tiny spec (about 1 s, no Dask)."""

from __future__ import annotations

import io

import numpy as np
import pytest

PLOTS = ("plot-status", "plot-comparison", "plot-distributions", "plot-parameter", "plot-envelopes")
PID_ORANGE = np.array([255, 127, 14])  # second controller's colour (the median line in the envelopes)


@pytest.fixture(scope="module")
def campaign_report_path(tmp_path_factory, tiny_campaign_spec):
    from auvtrack.campaign import load_campaign_spec, run_campaign
    from auvtrack.presentation.campaign_report import write_campaign_report

    root = tmp_path_factory.mktemp("campaign-browser")
    run_campaign(load_campaign_spec(tiny_campaign_spec(root)), root / "camp", workers=0)
    return write_campaign_report(root / "camp")


def _not_blank(shot: bytes) -> np.ndarray:
    from PIL import Image

    rgb = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"), dtype=int)
    assert rgb.astype(float).std() > 10.0, "screenshot is blank"
    return rgb


@pytest.mark.browser
def test_campaign_report_renders_in_headless_chromium(campaign_report_path, open_in_chromium):
    with open_in_chromium(campaign_report_path) as (page, errors):
        page.wait_for_function(
            f"document.querySelectorAll('.js-plotly-plot').length === {len(PLOTS)} && "
            + " && ".join(f"document.querySelector('#{p} svg.main-svg') !== null" for p in PLOTS),
            timeout=20_000,
        )
        page.wait_for_timeout(300)
        counts = page.evaluate("""() => ({
            bars: document.querySelectorAll('#plot-status .barlayer .trace').length,
            boxes: document.querySelectorAll('#plot-distributions .boxlayer .trace').length,
            lines: document.querySelectorAll('#plot-envelopes .scatterlayer .trace path.js-line').length,
            fills: document.querySelectorAll('#plot-envelopes .scatterlayer .trace path.js-fill').length,
            points: document.querySelectorAll('#plot-parameter .scatterlayer .point').length,
        })""")
        controllers_text = page.inner_text("#controllers-table")
        worst_text = page.inner_text("#worst-table")
        shots = {p: page.locator(f"#{p}").screenshot() for p in ("plot-status", "plot-envelopes")}

    assert errors == []
    assert counts["bars"] >= 2  # one stacked bar trace per status (ok and at least one failure)
    assert counts["boxes"] >= 2 * 4  # two controllers in each of the error rows
    assert counts["fills"] >= 2 * 2  # a 95 % band per controller, position and Euler rows
    assert counts["lines"] >= 2 * 3  # medians (2 rows) and runs still flying, per controller
    assert counts["points"] >= 2
    assert "pid-los" in controllers_text and "bs" in controllers_text
    assert "auvtrack campaign rerun" in worst_text
    for shot in shots.values():
        _not_blank(shot)
    rgb = _not_blank(shots["plot-envelopes"])
    orange = (np.abs(rgb - PID_ORANGE).sum(axis=-1) < 60).sum()
    assert orange > 200, f"only {orange} pixels of the pid-los median line"

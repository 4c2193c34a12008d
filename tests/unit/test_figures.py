"""Reproduction figures: titles carry the scenario, paper naming and claim bands only on the paper's scenario,
fin commands clipped with their excursions marked, equal 3-D scale."""

import numpy as np
import pytest

from auvtrack.analysis.reproduction import TIMESERIES_COLUMNS


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _ts(n=501, spike=1e6):
    t = np.linspace(0.0, 50.0, n)
    ts = {c: np.zeros(n) for c in TIMESERIES_COLUMNS}
    ts["t"] = t
    ts["x"] = ts["x_ref"] = 10 * np.cos(0.1 * t)
    ts["y"] = ts["y_ref"] = 10 * np.sin(0.1 * t)
    ts["z"] = ts["z_ref"] = 0.1 * t
    ts["T"] = np.full(n, 100.0)
    ts["T"][0] = -8.7e4
    ts["delta_r_cmd"] = np.full(n, 0.1)
    ts["delta_r_cmd"][:5] = spike
    ts["delta_r"] = np.clip(ts["delta_r_cmd"], -0.5, 0.5)
    return ts


@pytest.fixture(scope="module")
def x_figures():
    """The figures of the synthetic run on a non-paper scenario "x", drawn once (seconds each time) and only
    read by the tests below (closing them in ``_close_figures`` leaves their axes readable)."""
    from auvtrack.presentation.figures import reproduction_figures

    return reproduction_figures(_ts(), fin_limit_rad=np.radians(30), scenario="x")


@pytest.mark.parametrize("scenario,paper", [("paper-helix", True), ("spline", False)])
def test_titles_and_claim_marks(scenario, paper):
    from auvtrack.presentation.figures import reproduction_figures

    figs = reproduction_figures(_ts(), fin_limit_rad=np.radians(30), title="corrected law", scenario=scenario)
    for name, fig in figs.items():
        title = fig.axes[0].get_title() if name == "fig2" else fig._suptitle.get_text()
        assert scenario in title
        assert ("Fig." in title) is paper
    labels = [t for ax in figs["fig6"].axes for t in ax.get_legend_handles_labels()[1]]
    assert any("paper" in t for t in labels) is paper


def test_fin_commands_clipped_and_excursions_marked(x_figures):
    fig = x_figures["fig3"]
    ax = fig.axes[4]  # (e) rudder, whole run
    lo, hi = ax.get_ylim()
    assert hi < 50.0 and lo > -50.0  # not autoscaled to the 5.7e7 deg command
    labels = ax.get_legend_handles_labels()[1]
    assert any("beyond" in t for t in labels) and any("limit" in t for t in labels)
    tax = fig.axes[6]  # (g) thrust: range from t > 5 s, spike annotated
    assert tax.get_ylim()[0] > -1e3 and any("off scale" in c.get_text() for c in tax.texts)


def test_fig2_equal_scale(x_figures):
    ax = x_figures["fig2"].axes[0]
    a = ax.get_box_aspect()
    np.testing.assert_allclose(a / a[0], np.array([20.0, 20.0, 5.0]) / 20.0, rtol=0.05)

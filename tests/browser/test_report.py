"""The HTML report: its content (fast, no browser), its input checks, and how it renders in
headless Chromium (``@pytest.mark.browser``)."""

from __future__ import annotations

import io
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from auvtrack.errors import ConfigError
from auvtrack.presentation import report
from auvtrack.presentation.cli import main

# ----------------------------------------------------------------------------- content (no browser)


def test_report_is_self_contained(report_path):
    text = report_path.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src\s*=", text, flags=re.I), "external script reference"
    assert not re.search(r"<link[^>]+href\s*=\s*['\"]?https?:", text, flags=re.I)
    # plotly.js itself is embedded (its bundle defines the global)
    assert "window.Plotly" in text or "Plotly=" in text
    assert text.count("Plotly.newPlot(") == 5  # 3-D + time plots for each of the 2 variants, side by side


def test_report_has_every_variant_claims_and_provenance(report_path):
    text = report_path.read_text(encoding="utf-8")
    for name in ("paper", "consistent-roll"):
        assert f"id='variant-{name}'" in text
        assert f"<a href='#variant-{name}'>" in text
    claims = text[text.index("id='claims-table'") :]
    claims = claims[: claims.index("</table>")]
    assert claims.count("<tr>") == 2 + 5  # two header rows; 3 shared claims + one per variant
    assert "✔ holds" in claims and "✘ fails" in claims and "not evaluated" in claims
    assert "paper-helix" in text and "settings.gains.k1" in text  # flattened provenance
    assert "# Claims" in text  # claims.md shown verbatim
    assert "[diverged]" in text


def test_report_file_is_small(report_path):
    size_mb = report_path.stat().st_size / 1e6
    plotly_js_mb = 5.5  # the embedded library
    assert size_mb < plotly_js_mb + 2 * 1.5, f"{size_mb:.1f} MB for two 10001-step variants"


def test_decimate_minmax_keeps_extremes_and_bounds_length():
    rng = np.random.default_rng(3)
    t = np.arange(20_000) * 0.01
    y = rng.normal(size=t.size)
    y[12_345] = 50.0  # a one-sample spike (e.g. saturation) must survive
    y[777] = -40.0
    keep = report.decimate_minmax(t, y, 1000)
    assert len(keep) <= 1000
    assert np.all(np.diff(keep) > 0)
    assert keep[0] == 0 and keep[-1] == t.size - 1
    assert 12_345 in keep and 777 in keep
    assert np.array_equal(report.decimate_minmax(t[:500], y[:500], 1000), np.arange(500))


def test_time_traces_are_decimated_and_keep_saturation_peak(run_dir):
    run = report.load_run(run_dir)[0]
    fig = report._figure_time(run, max_points=400)
    lengths = [len(tr.x) for tr in fig.data]
    assert max(lengths) <= 400 and len(run.t) > 10 * 400
    cmd = next(tr for tr in fig.data if tr.name == "delta_r_cmd")
    assert np.min(cmd.y) == pytest.approx(np.rad2deg(run.columns["delta_r_cmd"].min()), rel=1e-6)
    assert fig.layout.yaxis7.type == "log"
    # saturation limits are drawn at +-30 deg on the fin row
    limits = sorted(shape.y0 for shape in fig.layout.shapes)
    assert limits == pytest.approx([-30.0, 30.0])


def test_attitude_glyphs_are_body_axes(run_dir):
    run = report.load_run(run_dir)[1]
    fig = report._figure_3d(run, max_points=3000, glyph_interval_s=10.0)
    glyph = next(tr for tr in fig.data if tr.name == "actual body x")
    # first glyph: origin, tip, gap; display axes are (East, North, depth)
    start = np.array([glyph.y[0], glyph.x[0], glyph.z[0]], dtype=float)
    tip = np.array([glyph.y[1], glyph.x[1], glyph.z[1]], dtype=float)
    c = run.columns
    theta, psi = c["theta"][0], c["psi"][0]
    forward = np.array([np.cos(psi) * np.cos(theta), np.sin(psi) * np.cos(theta), -np.sin(theta)])
    direction = (tip - start) / np.linalg.norm(tip - start)
    assert direction == pytest.approx(forward, abs=1e-5)
    assert len(glyph.x) == 3 * 21  # 0, 10, ..., 200 s
    assert fig.layout.scene.zaxis.autorange == "reversed"  # depth drawn downwards


def test_side_by_side_table_holds_the_comparison_metrics(report_path, run_dir):
    from auvtrack.analysis.comparison import comparison_metrics

    text = report_path.read_text(encoding="utf-8")
    assert "<a href='#comparison'>" in text and 'id="plot-comparison"' in text
    table = text[text.index("<table id='comparison-table'>") :]
    table = table[: table.index("</table>")]
    runs = report.load_run(run_dir)
    assert re.findall(r"<th>([^<]*)</th>", table.split("</tr>")[0])[1:] == [r.name for r in runs]
    limit = np.radians(30.0)
    for key, scale in (("rms_path_error_m", 1.0), ("settle_time_s", 1.0), ("time_at_limit_delta_r", 100.0)):
        row = re.search(rf"<tr data-metric='{key}'>(.*?)</tr>", table).group(1)
        cells = [re.sub(r"<[^>]+>", "", c) for c in re.findall(r"<td[^>]*>(.*?)</td>", row)]
        limits = {f: limit for f in ("delta_r", "delta_s", "delta_b")}
        assert cells == [report._fmt(comparison_metrics(r.columns, limits=limits)[key] * scale) for r in runs]
    # the rudder command exceeds the 30 deg limit for the first seconds: some time at the limit, less for "paper"
    rudder = re.search(r"<tr data-metric='time_at_limit_delta_r'>(.*?)</tr>", table).group(1)
    assert "class='best'" in rudder


def test_single_variant_has_no_side_by_side_section(tmp_path, make_run):
    run = _small_run(tmp_path, make_run)
    text = report.write_report(run / "paper", out=tmp_path / "one.html").read_text(encoding="utf-8")
    assert "id='comparison'" not in text and text.count("Plotly.newPlot(") == 2


def test_user_strings_are_escaped(tmp_path, make_run):
    run = make_run(tmp_path / "r<b>&'x", duration_s=4.0, dt=0.1)
    shutil.move(run / "paper", run / "a<i>&'b")
    path = run / "a<i>&'b" / "summary.json"
    summary = json.loads(path.read_text())
    summary["scenario"] = "<script>alert('scenario')</script>"
    summary["variant"] = "<script>alert('variant')</script>"
    path.write_text(json.dumps(summary))
    text = report.write_report(run).read_text(encoding="utf-8")
    assert "<script>alert(" not in text
    assert "&lt;script&gt;alert(&#39;scenario&#39;)&lt;/script&gt;" in text  # settings table
    assert "variant &lt;script&gt;alert(&#39;variant&#39;)&lt;/script&gt;, plant" in text
    assert "<title>auvtrack report: r&lt;b&gt;&amp;&#39;x</title>" in text
    assert "<th>a&lt;i&gt;&amp;&#39;b</th>" in text and "<i>" not in text


# ----------------------------------------------------------------------------- bad input


def _small_run(tmp_path, make_run):
    return make_run(tmp_path / "small", duration_s=4.0, dt=0.1)


def _cli(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def test_cli_writes_report(tmp_path, capsys, make_run):
    run = _small_run(tmp_path, make_run)
    code, out, err = _cli(["report", str(run)], capsys)
    assert code == 0, err
    assert (run / "report.html").is_file() and str(run / "report.html") in out


def _drop_column(path: Path, column: str) -> None:
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    k = header.index(column)
    path.write_text("\n".join(",".join(v for i, v in enumerate(line.split(",")) if i != k) for line in lines))


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (lambda d: shutil.rmtree(d / "paper"), None),  # still fine: one variant left
        (
            lambda d: (d / "paper" / "timeseries.csv").unlink(),
            r"paper: missing timeseries\.parquet \(or timeseries\.csv\)",
        ),
        (lambda d: (d / "paper" / "summary.json").unlink(), r"paper/summary\.json: missing"),
        (lambda d: _drop_column(d / "paper" / "timeseries.csv", "V3"), r"timeseries\.csv: missing column\(s\) V3;"),
        (lambda d: (d / "paper" / "timeseries.csv").write_text(""), r"timeseries\.csv: not a readable CSV"),
        (
            lambda d: (d / "paper" / "timeseries.csv").write_text(",".join(report.TIMESERIES_COLUMNS) + "\n"),
            r"timeseries\.csv: has 0 data row",
        ),
        (lambda d: (d / "paper" / "summary.json").write_text("{not json"), r"summary\.json: not a readable JSON"),
        (
            lambda d: (d / "paper" / "summary.json").write_text(json.dumps({"variant": "paper"})),
            r"summary\.json: missing key\(s\) plant, status",
        ),
    ],
)
def test_bad_run_dir_is_one_line_exit_2_and_no_output(tmp_path, capsys, make_run, damage, expected):
    run = _small_run(tmp_path, make_run)
    damage(run)
    code, out, err = _cli(["report", str(run)], capsys)
    if expected is None:
        assert code == 0
        return
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("auvtrack: error: ")
    assert re.search(expected, err), err
    assert "Traceback" not in err
    assert not (run / "report.html").exists()
    assert not list(run.glob(".report.html.*"))  # no temporary file left behind


def test_non_numeric_value_names_row_and_column(tmp_path, make_run):
    run = _small_run(tmp_path, make_run)
    path = run / "paper" / "timeseries.csv"
    lines = path.read_text().splitlines()
    fields = lines[3].split(",")
    fields[report.TIMESERIES_COLUMNS.index("delta_s")] = "abc"
    lines[3] = ",".join(fields)
    path.write_text("\n".join(lines))
    with pytest.raises(ConfigError, match=r"timeseries\.csv: column 'delta_s' row 3 is not a number"):
        report.write_report(run)


def test_missing_or_empty_directory(tmp_path):
    with pytest.raises(ConfigError, match="no such run directory"):
        report.write_report(tmp_path / "nope")
    (tmp_path / "empty" / "figures").mkdir(parents=True)
    with pytest.raises(ConfigError, match="no variant directories"):
        report.write_report(tmp_path / "empty")
    assert not (tmp_path / "empty" / "report.html").exists()


def test_single_variant_directory_and_out_option(tmp_path, make_run):
    run = _small_run(tmp_path, make_run)
    target = tmp_path / "elsewhere" / "r.html"
    assert report.write_report(run / "paper", out=target) == target
    assert target.read_text(encoding="utf-8").count("class='variant'") == 1


def test_non_increasing_time_is_rejected(tmp_path, make_run):
    run = _small_run(tmp_path, make_run)
    path = run / "paper" / "timeseries.csv"
    lines = path.read_text().splitlines()
    lines[2], lines[3] = lines[3], lines[2]
    path.write_text("\n".join(lines))
    with pytest.raises(ConfigError, match="strictly increasing"):
        report.load_run(run)


# ----------------------------------------------------------------------------- browser


@pytest.mark.browser
def test_report_renders_in_headless_chromium(report_path, open_in_chromium):
    from PIL import Image

    with open_in_chromium(report_path) as (page, errors):
        page.wait_for_function(
            "document.querySelectorAll('.js-plotly-plot').length === 5 && "
            "document.querySelectorAll('.js-plotly-plot .gl-container canvas').length >= 2",
            timeout=20_000,
        )
        page.wait_for_timeout(500)  # let WebGL draw
        n_lines = page.evaluate("document.querySelectorAll('#plottime-0 .scatterlayer .trace path.js-line').length")
        n_svgs = page.evaluate("document.querySelectorAll('#plottime-0 svg.main-svg').length")
        claims_text = page.inner_text("#claims-table")
        # "first 20 s" button: every row of the shared time axis follows
        page.locator("#plottime-0 .updatemenu-button").nth(1).click()
        page.wait_for_function("document.getElementById('plottime-0')._fullLayout.xaxis7.range[1] < 21")
        ranges = page.evaluate(
            "[1,2,3,4,5,6,7].map(k => document.getElementById('plottime-0')"
            "._fullLayout['xaxis' + (k > 1 ? k : '')].range)"
        )
        shot_3d = page.locator("#plot3d-0").screenshot()
        shot_time = page.locator("#plottime-1").screenshot()

    assert errors == []
    assert ranges == [[0.0, 20.0]] * 7
    assert n_svgs >= 1 and n_lines >= 15  # 3+3+3+3+5+1+1 traces
    assert "consistent-roll" in claims_text and "position error < 5 mm after 15 s" in claims_text
    for shot in (shot_3d, shot_time):
        pixels = np.asarray(Image.open(io.BytesIO(shot)).convert("RGB"), dtype=float)
        assert pixels.std() > 10.0, "screenshot is blank"
    # the actual path (orange #ff7f0e) is drawn in the WebGL scene, not just the axes
    rgb = np.asarray(Image.open(io.BytesIO(shot_3d)).convert("RGB"), dtype=int)
    orange = (np.abs(rgb - np.array([255, 127, 14])).sum(axis=-1) < 60).sum()
    assert orange > 200, f"only {orange} path pixels in the 3-D view"


def test_diverged_values_become_gaps_not_infinities(tmp_path, make_run):
    run = _small_run(tmp_path, make_run)
    path = run / "paper" / "timeseries.csv"
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    for row, (col, value) in enumerate([("x", "inf"), ("V3", "1e45"), ("delta_r_cmd", "nan")], start=5):
        fields = lines[row].split(",")
        fields[header.index(col)] = value
        lines[row] = ",".join(fields)
    path.write_text("\n".join(lines))
    variant = next(v for v in report.load_run(run) if v.name == "paper")
    assert np.isinf(variant.columns["x"][4]) and np.isnan(variant.columns["delta_r_cmd"][6])
    traces = list(report._figure_time(variant, max_points=3000).data)
    traces += list(report._figure_3d(variant, max_points=3000, glyph_interval_s=1.0).data)
    for trace in traces:
        for axis in ("x", "y", "z"):
            values = getattr(trace, axis, None)
            if values is not None:
                assert not np.isinf(np.asarray(values, dtype=float)).any(), trace.name
    v3 = next(tr for tr in traces if tr.name == "V3")
    assert np.isnan(v3.y[5]) and np.isfinite(v3.y[4])  # 1e45 overflows float32 -> shown as a gap


def test_claims_are_matched_by_id_and_show_their_rule(tmp_path, make_run):
    run = _small_run(tmp_path, make_run)
    for k, name in enumerate(("paper", "consistent-roll")):
        path = run / name / "summary.json"
        summary = json.loads(path.read_text())
        summary["claims"] = [
            {
                "id": "pos",
                "claim": f"wording {k}",
                "paper": "5 mm",
                "measured": f"{k} mm",
                "holds": k == 0,
                "rule": "max |e| <= 2 x 5 mm after 15 s",
            }
        ]
        path.write_text(json.dumps(summary))
    text = report.write_report(run).read_text(encoding="utf-8")
    claims = text[text.index("id='claims-table'") :]
    claims = claims[: claims.index("</table>")]
    assert claims.count("<tr>") == 3  # one claim row under the two header rows
    assert "0 mm" in claims and "1 mm" in claims
    assert "title='max |e| &lt;= 2 x 5 mm after 15 s'" in claims

"""The campaign HTML report (presentation/campaign_report.py): written by `auvtrack campaign` by
default and by `auvtrack report DIR` for a campaign directory; self-contained, every controller,
the numbers of summary.json; a bad directory is one line, exit 2 and no file."""

from __future__ import annotations

import html
import json
import re
import shutil
import warnings

import numpy as np
import pytest

from auvtrack.errors import ConfigError
from auvtrack.presentation import campaign_report
from auvtrack.presentation.cli import main
from auvtrack.presentation.report import _fmt

CONTROLLERS = ("bs", "pid-los")


def _cli(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out, err = capsys.readouterr()
    return exc.value.code, out, err


@pytest.fixture(scope="module")
def campaign_dir(tmp_path_factory, tiny_campaign_spec):
    """A finished campaign, run through the CLI (which writes report.html by default)."""
    root = tmp_path_factory.mktemp("campaign")
    out = root / "camp"
    with pytest.raises(SystemExit) as exc:
        main(["campaign", str(tiny_campaign_spec(root)), "--out", str(out), "--workers", "0", "-q", "--no-figures"])
    assert exc.value.code == 0
    return out


@pytest.fixture(scope="module")
def text(campaign_dir):
    return (campaign_dir / "report.html").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def summary(campaign_dir):
    return json.loads((campaign_dir / "summary.json").read_text(encoding="utf-8"))


def _table(text, table_id):
    start = text.index(f"<table id='{table_id}'>")
    return text[start : text.index("</table>", start)]


def _row(table, attr, value):
    m = re.search(rf"<tr {attr}='{re.escape(value)}'>(.*?)</tr>", table)
    assert m, f"no row {attr}={value!r}"
    return m.group(1)


def _cells(row):
    return [html.unescape(re.sub(r"<[^>]+>", "", c)).strip() for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", row)]


# ----------------------------------------------------------------------------- content


def test_campaign_writes_a_self_contained_report_by_default(text):
    assert not re.search(r"<script[^>]+src\s*=\s*['\"]?https?:", text, flags=re.I)
    assert not re.search(r"<script[^>]+src\s*=", text, flags=re.I), "external script reference"
    assert not re.search(r"<link[^>]+href\s*=\s*['\"]?https?:", text, flags=re.I)
    assert "window.Plotly" in text or "Plotly=" in text  # plotly.js is embedded
    # status bars, side by side, distributions, success vs parameter error, envelopes
    assert text.count("Plotly.newPlot(") == 5
    for div_id in ("plot-status", "plot-comparison", "plot-distributions", "plot-parameter", "plot-envelopes"):
        assert f'id="{div_id}"' in text


def test_every_controller_is_present(text, summary):
    assert tuple(summary["controllers"]) == CONTROLLERS
    controllers = _table(text, "controllers-table")
    worst = _table(text, "worst-table")
    distributions = _table(text, "distributions-table")
    for name in CONTROLLERS:
        _row(controllers, "data-controller", name)
        assert f"<th colspan=2>{name}</th>" in distributions
        assert worst.count(f"<tr data-controller='{name}'>") == 3  # [metrics] worst_runs = 3
        assert f"--controller {name}" in worst


def test_side_by_side_numbers_match_summary_json(text, summary):
    controllers = _table(text, "controllers-table")
    statuses = set()
    for name, c in summary["controllers"].items():
        cells = _cells(_row(controllers, "data-controller", name))
        assert cells[:4] == [name, str(c["runs_total"]), str(c["runs_ok"]), str(c["runs_failed"])]
        assert cells[4] == f"{100 * c['success_rate']:.1f} %"
        for status, n in c["status_counts"].items():
            assert f"{status} {n}" in cells[5]
        statuses |= set(c["status_counts"])
    assert len(statuses) >= 2, "the test campaign should have more than one outcome"
    # the status bars are drawn from the same counts
    fig = campaign_report._figure_status(summary)
    for bar in (tr for tr in fig.data if tr.type == "bar"):
        assert list(bar.y) == [summary["controllers"][n]["status_counts"].get(bar.name, 0) for n in CONTROLLERS]


def test_distribution_numbers_match_summary_json(text, summary):
    table = _table(text, "distributions-table")
    checked = 0
    for metric in ("final_position_error_m", "max_position_error_m", "final_euler_error_deg", "max_euler_error_deg"):
        cells = _cells(_row(table, "data-metric", metric))[1:]
        for k, name in enumerate(CONTROLLERS):
            d = summary["controllers"][name]["distributions"][metric]
            for j, which in enumerate(("ok_runs", "all_runs")):
                s = d[which]
                cell = cells[2 * k + j]
                if s["n"] == 0:
                    assert cell == "–"
                    continue
                assert cell == f"{_fmt(s['median'])} / {_fmt(s['p95'])} / {_fmt(s['max'])} (n = {s['n']})"
                checked += 1
    assert checked >= 8


def test_worst_runs_have_seeds_and_rerun_commands(text, summary, campaign_dir):
    worst = _table(text, "worst-table")
    for name, c in summary["controllers"].items():
        for w in c["worst_runs"]:
            assert str(w["seed"]) in worst
            assert html.escape(f"auvtrack campaign rerun {campaign_dir} {w['run_id']} --controller {name}") in worst


def test_manifest_and_provenance(text, campaign_dir):
    manifest = json.loads((campaign_dir / "manifest.json").read_text(encoding="utf-8"))
    provenance = _cells(_table(text, "provenance-table"))
    pairs = dict(zip(provenance[0::2], provenance[1::2]))
    assert pairs["spec hash"] == manifest["spec_hash"]
    assert pairs["package version"] == manifest["package_version"]
    assert pairs["master seed"] == "5" == str(manifest["master_seed"])
    assert pairs["started at"] == manifest["started_at"]
    assert "campaign spec (TOML, as started)" in text
    # the spec text is shown escaped (Jinja2 autoescape writes a double quote as &#34;) and reads back verbatim
    spec_pre = text[text.index("campaign spec (TOML, as started)") :]
    spec_pre = spec_pre[spec_pre.index("<pre>") + 5 : spec_pre.index("</pre>")]
    assert 'name = "report-test"' not in spec_pre and "name = &#34;report-test&#34;" in spec_pre
    assert html.unescape(spec_pre) == manifest["spec_text"]


def test_side_by_side_medians_match_the_result_files(text, campaign_dir):
    _, _, results = campaign_report.load_campaign(campaign_dir)
    table = _table(text, "comparison-table")
    assert "<a href='#comparison'>" in text
    checked = 0
    for key, column, scale in (
        ("final_position_error_m", "final_position_error_m", 1.0),
        ("settle_time_s", "settle_time_s", 1.0),
        ("final_euler_error_rad", "final_euler_error_deg", 1.0),  # the campaign's own column, shown in deg
    ):
        cells = _cells(_row(table, "data-metric", key))[1:]
        for name, cell in zip(CONTROLLERS, cells):
            v = results.loc[results["controller"] == name, column].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            if v.size == 0:
                assert cell == "–"
                continue
            checked += 1
            expected = f"{_fmt(float(np.median(v)) * scale)} ({_fmt(float(np.percentile(v, 95)) * scale)}) n = {v.size}"
            assert cell == expected
    assert checked >= 4


def test_campaign_user_strings_are_escaped(campaign_dir, tmp_path):
    d = tmp_path / "esc"
    shutil.copytree(campaign_dir, d)
    manifest = json.loads((d / "manifest.json").read_text(encoding="utf-8"))
    manifest["spec_name"] = "<script>alert('name')</script>"
    (d / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
    page = campaign_report.write_campaign_report(d).read_text(encoding="utf-8")
    assert "<script>alert(" not in page
    assert "<title>auvtrack campaign report: &lt;script&gt;alert(&#39;name&#39;)&lt;/script&gt;</title>" in page
    provenance = dict(zip(*[iter(_cells(_table(page, "provenance-table")))] * 2))
    assert provenance["campaign"] == "<script>alert('name')</script>"  # shown as text


def test_envelope_is_median_and_central_95_percent_band_of_runs_still_flying():
    rng = np.random.default_rng(0)
    traces = rng.lognormal(size=(400, 5))
    traces[:200, 3:] = np.nan  # half the runs stopped
    traces[:, 4] = np.nan  # no run left: no warning, NaN envelope
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        low, med, high, flying = campaign_report.envelope(traces)
    assert flying.tolist() == [400, 400, 400, 200, 0]
    assert med[0] == pytest.approx(np.median(traces[:, 0]))
    assert low[3] == pytest.approx(np.percentile(traces[200:, 3], 2.5))
    assert high[1] == pytest.approx(np.percentile(traces[:, 1], 97.5))
    assert np.isnan([low[4], med[4], high[4]]).all()


def test_envelope_traces_cover_the_stored_trace_interval(campaign_dir):
    manifest, summary, results = campaign_report.load_campaign(campaign_dir)
    fig = campaign_report._figure_envelopes(results, list(CONTROLLERS), 0.5)
    median = next(tr for tr in fig.data if tr.name == "bs" and tr.showlegend)
    assert len(median.x) == 10.0 / 0.5 + 1 and median.x[-1] == pytest.approx(10.0)


# ----------------------------------------------------------------------------- commands


def test_report_command_detects_a_campaign_directory(campaign_dir, tmp_path, capsys):
    target = tmp_path / "elsewhere" / "c.html"
    code, out, err = _cli(["report", str(campaign_dir), "--out", str(target)], capsys)
    assert code == 0, err
    assert str(target) in out
    page = target.read_text(encoding="utf-8")
    assert "auvtrack campaign report: report-test" in page and "id='controllers-table'" in page
    assert campaign_report.is_campaign_dir(campaign_dir) and not campaign_report.is_campaign_dir(tmp_path)


def test_no_report_flag(tmp_path, capsys, tiny_campaign_spec):
    out = tmp_path / "c"
    code, _, err = _cli(
        [
            "campaign",
            str(tiny_campaign_spec(tmp_path, runs=2, duration=2.0)),
            "--out",
            str(out),
            "--workers",
            "0",
            "-q",
            "--no-figures",
            "--no-report",
        ],
        capsys,
    )
    assert code == 0, err
    assert (out / "summary.json").is_file() and not (out / "report.html").exists()


def test_unfinished_campaign_is_reported_from_its_result_files(campaign_dir, tmp_path):
    d = tmp_path / "partial"
    shutil.copytree(campaign_dir, d)
    (d / "summary.json").unlink()
    page = campaign_report.write_campaign_report(d).read_text(encoding="utf-8")
    assert "The campaign has not finished" in page
    assert _table(page, "controllers-table") == _table(
        (campaign_dir / "report.html").read_text(encoding="utf-8"), "controllers-table"
    )


def _corrupt_first_batch(d):
    path = sorted((d / "results").glob("batch-*.parquet"))[0]
    path.write_bytes(b"PAR1 not really")


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (lambda d: (d / "manifest.json").unlink(), r"manifest\.json: missing"),
        (lambda d: (d / "manifest.json").write_text("{not json"), r"manifest\.json: not a readable campaign manifest"),
        (lambda d: (d / "manifest.json").write_text("[1, 2]"), r"manifest\.json: must hold a JSON object"),
        (
            lambda d: (d / "manifest.json").write_text('{"spec_hash": "x"}'),
            r"manifest\.json: missing key\(s\) spec_name",
        ),
        (lambda d: shutil.rmtree(d / "results"), r"results: no result files"),
        (_corrupt_first_batch, r"results/batch-\d+-\d+\.parquet: not a readable Parquet file"),
        (lambda d: (d / "summary.json").write_text("{"), r"summary\.json: not a readable campaign summary"),
        (
            lambda d: (d / "summary.json").write_text('{"controllers": {}}'),
            r"summary\.json: missing or empty 'controllers'",
        ),
    ],
)
def test_bad_campaign_dir_is_one_line_exit_2_and_no_file(campaign_dir, tmp_path, capsys, damage, expected):
    d = tmp_path / "bad"
    shutil.copytree(campaign_dir, d)
    (d / "report.html").unlink()
    damage(d)
    code, out, err = _cli(["report", str(d)], capsys)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("auvtrack: error: "), err
    assert re.search(expected, err), err
    assert "Traceback" not in err and out == ""
    assert not (d / "report.html").exists()
    assert not list(d.glob(".report.html.*"))  # no temporary file left behind


def test_missing_directory_names_it(tmp_path):
    with pytest.raises(ConfigError, match=r"nope: no such campaign directory"):
        campaign_report.write_campaign_report(tmp_path / "nope")
    assert not (tmp_path / "nope").exists()

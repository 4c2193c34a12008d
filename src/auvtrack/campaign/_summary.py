"""Campaign summary: success rates, distributions (median, 95th percentile, max), worst runs,
controllers side by side on the same sampled runs.  Pure functions of the result table."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ._spec import CampaignSpec

__all__ = ["summarize", "summary_markdown", "DISTRIBUTION_METRICS"]

DISTRIBUTION_METRICS = (
    "final_position_error_m",
    "max_position_error_m",
    "final_euler_error_deg",
    "max_euler_error_deg",
    "settle_time_s",
    "rudder_saturated_fraction",
    "stern_saturated_fraction",
    "rms_path_error_m",
    "max_path_error_m",
    "rms_polyline_error_m",
    "time_per_step_median_s",
)
"""Metrics summarised per controller (those the result rows hold: the path metrics come from path-following
campaigns, ``campaign._pathrun``)."""


def _stats(values) -> dict[str, Any]:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return dict(n=0, median=None, p95=None, max=None)
    return dict(n=int(len(v)), median=float(np.median(v)), p95=float(np.percentile(v, 95)), max=float(v.max()))


def _controller_summary(spec: CampaignSpec, df, name: str) -> dict[str, Any]:
    d = df[df["controller"] == name]
    ok = d["status"] == "ok"
    counts = {str(k): int(v) for k, v in d["status"].value_counts().sort_index().items()}
    dist: dict[str, Any] = {}
    for m in DISTRIBUTION_METRICS:
        if m in d.columns:
            dist[m] = dict(ok_runs=_stats(d.loc[ok, m]), all_runs=_stats(d[m]))
    worst = []
    if spec.worst_runs:
        key = d["max_position_error_m"].fillna(np.inf)
        for _, r in (
            d.assign(_k=key).sort_values(["_k", "run_id"], ascending=[False, True]).head(spec.worst_runs).iterrows()
        ):
            worst.append(
                dict(
                    run_id=int(r["run_id"]),
                    seed=int(r["seed"]),
                    status=str(r["status"]),
                    message=str(r["message"]),
                    max_position_error_m=_f(r["max_position_error_m"]),
                    final_position_error_m=_f(r["final_position_error_m"]),
                    rerun=f"auvtrack campaign rerun DIR {int(r['run_id'])} --controller {name}",
                )
            )
    n = int(len(d))
    return dict(
        runs_total=n,
        runs_ok=int(ok.sum()),
        runs_failed=n - int(ok.sum()),
        success_rate=(float(ok.sum()) / n) if n else None,
        status_counts=counts,
        distributions=dist,
        worst_runs=worst,
    )


def _f(x):
    x = float(x)
    return x if math.isfinite(x) else None


def summarize(spec: CampaignSpec, df, *, manifest: dict | None = None) -> dict[str, Any]:
    """The content of ``summary.json``.

    ``runs_total``, ``runs_ok``, ``runs_failed`` and ``success_rate`` at the top level are those of
    the first controller of the spec (the campaign's subject); ``controllers`` has every controller,
    all on the same sampled runs; ``paired`` counts the runs each controller alone got right.
    """
    names = [c.name for c in spec.controllers]
    per = {n: _controller_summary(spec, df, n) for n in names}
    first = per[names[0]]
    paired = {}
    if len(names) > 1:
        ok = {n: set(df.loc[(df["controller"] == n) & (df["status"] == "ok"), "run_id"]) for n in names}
        for a in names:
            for b in names:
                if a < b:
                    paired[f"{a}|{b}"] = dict(
                        both_ok=len(ok[a] & ok[b]), only_ok=[{a: len(ok[a] - ok[b])}, {b: len(ok[b] - ok[a])}]
                    )
    runs_done = int(df["run_id"].nunique())
    return dict(
        campaign=spec.name,
        spec_hash=spec.hash(),
        runs=spec.runs,
        runs_done=runs_done,
        runs_total=first["runs_total"],
        runs_ok=first["runs_ok"],
        runs_failed=first["runs_failed"],
        success_rate=first["success_rate"],
        primary_controller=names[0],
        controllers=per,
        paired=paired,
        scenario=dict(
            trajectory=spec.trajectory,
            duration_s=spec.duration_s,
            dt_s=spec.dt_s,
            fin_limit_deg=spec.fin_limit_deg,
            divergence_m=spec.divergence_m,
            settle_position_m=spec.settle_position_m,
        ),
        sampling=dict(
            master_seed=spec.master_seed,
            parameter_fraction=spec.parameter_fraction.to_json(),
            parameter_signs=spec.parameter_signs,
            initial_signs=spec.initial_signs,
            current_speed_m_s=spec.current_speed_m_s.to_json(),
        ),
        package_version=(manifest or {}).get("package_version"),
        started_at=(manifest or {}).get("started_at"),
    )


def _fmt(x, digits=4):
    return "-" if x is None else f"{x:.{digits}g}"


def summary_markdown(summary: dict[str, Any]) -> str:
    """``summary.md``: the same numbers as ``summary.json``, for reading."""
    lines = [
        f"# Campaign `{summary['campaign']}`",
        "",
        f"{summary['runs_done']} of {summary['runs']} sampled runs done; spec hash "
        f"`{summary['spec_hash'][:12]}`; master seed {summary['sampling']['master_seed']}; "
        f"{summary['scenario']['trajectory']}, {summary['scenario']['duration_s']:g} s at dt = "
        f"{summary['scenario']['dt_s']:g} s, fins +/- {summary['scenario']['fin_limit_deg']:g} deg, runs stop "
        f"when the position error exceeds {summary['scenario']['divergence_m']:g} m.",
        "",
        "## Controllers side by side (same sampled runs)",
        "",
        "| controller | runs | ok | failed | success rate | statuses |",
        "|---|---|---|---|---|---|",
    ]
    for name, c in summary["controllers"].items():
        st = ", ".join(f"{k} {v}" for k, v in c["status_counts"].items())
        rate = "-" if c["success_rate"] is None else f"{100 * c['success_rate']:.1f} %"
        lines.append(f"| {name} | {c['runs_total']} | {c['runs_ok']} | {c['runs_failed']} | {rate} | {st} |")
    lines += [
        "",
        "## Distributions (runs that ended ok; median / 95th percentile / max)",
        "",
        "| metric | " + " | ".join(summary["controllers"]) + " |",
        "|---|" + "---|" * len(summary["controllers"]),
    ]
    for m in DISTRIBUTION_METRICS:
        if not any(m in c["distributions"] for c in summary["controllers"].values()):
            continue
        cells = []
        for c in summary["controllers"].values():
            s = c["distributions"].get(m, {}).get("ok_runs")
            cells.append("-" if not s or s["n"] == 0 else f"{_fmt(s['median'])} / {_fmt(s['p95'])} / {_fmt(s['max'])}")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Peak position error over all runs (including failed ones; failed runs stop at the divergence threshold):",
        "",
    ]
    for name, c in summary["controllers"].items():
        s = c["distributions"]["max_position_error_m"]["all_runs"]
        lines.append(
            f"- {name}: median {_fmt(s['median'])} m, 95th percentile {_fmt(s['p95'])} m, max {_fmt(s['max'])} m"
        )
    for name, c in summary["controllers"].items():
        if not c["worst_runs"]:
            continue
        lines += [
            "",
            f"## Worst runs of {name} (by peak position error)",
            "",
            "| run | seed | status | peak error [m] | final error [m] | rerun |",
            "|---|---|---|---|---|---|",
        ]
        for w in c["worst_runs"]:
            lines.append(
                f"| {w['run_id']} | {w['seed']} | {w['status']} | {_fmt(w['max_position_error_m'])} | "
                f"{_fmt(w['final_position_error_m'])} | `{w['rerun']}` |"
            )
    if summary.get("paired"):
        lines += ["", "## Paired outcomes", ""]
        for k, v in summary["paired"].items():
            a, b = k.split("|")
            lines.append(
                f"- {a} and {b} both ok on {v['both_ok']} runs; only {a}: {v['only_ok'][0][a]}, "
                f"only {b}: {v['only_ok'][1][b]}"
            )
    return "\n".join(lines) + "\n"

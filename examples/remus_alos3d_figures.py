"""Figures and numbers of docs/baselines.md: the MSS SIMremus100.m ALOS demo, ours next to MSS's.

Usage: .venv/bin/python examples/remus_alos3d_figures.py [--out docs/img]

Runs examples/remus-alos3d.toml with ``alos3d`` (the file's integration scheme and numpy seed; also
with Euler-angle RK4), and once more with the Octave run's own random draws (tests/data/octave_randn_state1_draws.csv.gz) on the same
integration scheme as that Octave run, then draws MSS-style figures (3-D path, North-East and
Down-East, y_e and z_e against time, crab-angle estimates) with the MSS/Octave data of
tests/data/mss_remus100_alos3d_demo.csv, and prints the table of RMS/max path errors.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from auvtrack.simulation.path_following import path_error_metrics
from auvtrack.simulation.path_following_scenario import load_path_following_scenario, run_path_following_scenario

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"


def load_mss(name: str) -> dict[str, np.ndarray] | None:
    path = DATA / name
    if not path.exists():
        return None
    with path.open() as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    head, body = rows[0], np.array(rows[1:], dtype=float)
    return {h: body[:, i] for i, h in enumerate(head)}


def crab_angles(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MSS's plotted crab angles: vertical alpha_c = theta - gamma, horizontal beta_c."""
    u, v, w, phi, theta = x[:, 0], x[:, 1], x[:, 2], x[:, 9], x[:, 10]
    U = np.sqrt(u ** 2 + v ** 2 + w ** 2)
    gamma = np.arcsin((u * np.sin(theta) - (v * np.sin(phi) + w * np.cos(phi)) * np.cos(theta)) / U)
    beta_c = np.arctan2(v * np.cos(phi) - w * np.sin(phi),
                        u * np.cos(theta) + (v * np.sin(phi) + w * np.cos(phi)) * np.sin(theta))
    return theta - gamma, beta_c


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    args = ap.parse_args()
    out = Path(args.out)
    sc = load_path_following_scenario(ROOT / "examples" / "remus-alos3d.toml")
    main_label = f"auvtrack (numpy seed {sc.seed}, {sc.kinematics})"
    runs = {main_label: run_path_following_scenario(sc)}
    if sc.kinematics != "euler":
        runs[f"auvtrack (numpy seed {sc.seed}, euler RK4)"] = run_path_following_scenario(sc, kinematics="euler")
    draws = DATA / "octave_randn_state1_draws.csv.gz"
    mss = {}
    d = load_mss("mss_remus100_alos3d_demo.csv")      # MSS's default scheme: unit quaternions
    if d is not None:
        mss["quaternion"] = d
        noise = np.loadtxt(draws, delimiter=",")
        for kin in ("quaternion", "euler"):
            runs[f"auvtrack (Octave's draws, {kin})"] = run_path_following_scenario(sc, noise=noise, kinematics=kin)
    print("| run | RMS y_e [m] | max abs y_e [m] | RMS z_e [m] | max abs z_e [m] |")
    print("|---|---|---|---|---|")
    for label, r in runs.items():
        m = path_error_metrics(r.signal("y_e"), r.signal("z_e"), r.signal("waypoint_index"))
        print(f"| {label} | {m['rms_y_e_m']:.4f} | {m['max_abs_y_e_m']:.3f} | {m['rms_z_e_m']:.4f} | {m['max_abs_z_e_m']:.3f} |")
    rms = np.array([[path_error_metrics(r.signal("y_e"), r.signal("z_e"), r.signal("waypoint_index"))[k]
                     for k in ("rms_y_e_m", "rms_z_e_m")]
                    for r in (run_path_following_scenario(dataclasses.replace(sc, seed=s)) for s in range(1, 9))])
    print(f"| auvtrack, numpy seeds 1-8, {sc.kinematics}: mean (std) | {rms[:, 0].mean():.4f} ({rms[:, 0].std(ddof=1):.4f})"
          f" | | {rms[:, 1].mean():.4f} ({rms[:, 1].std(ddof=1):.4f}) | |")
    m = load_mss("mss_remus100_alos3d_demo_metrics.csv")
    if m is not None:
        print(f"| MSS in Octave, randn state 1, quaternion | {m['rms_y_e_m'][0]:.4f} | {m['max_abs_y_e_m'][0]:.3f} |"
              f" {m['rms_z_e_m'][0]:.4f} | {m['max_abs_z_e_m'][0]:.3f} |")
    ours = runs[main_label]
    ref_kin = "quaternion" if mss else None
    ref = mss.get(ref_kin) if ref_kin else None
    W = sc.path.points
    # 3-D path
    fig = plt.figure(figsize=(7, 5.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(ours.x[:, 7], ours.x[:, 6], ours.x[:, 8], label="auvtrack alos3d")
    if ref is not None:
        ax.plot(ref["y"], ref["x"], ref["z"], "--", label=f"MSS in Octave ({ref_kin})")
    ax.plot(W[:, 1], W[:, 0], W[:, 2], "ro", label="waypoints")
    ax.set_xlabel("East (m)"), ax.set_ylabel("North (m)"), ax.set_zlabel("Down (m)")
    ax.invert_zaxis()
    ax.view_init(30, -25 - 90)
    ax.legend(), ax.set_title("North-East-Down path")
    fig.tight_layout(), fig.savefig(out / "alos3d_path_3d.png", dpi=110), plt.close(fig)
    # North-East and Down-East
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7))
    a1.plot(ours.x[:, 7], ours.x[:, 6], label="auvtrack alos3d")
    a2.plot(ours.x[:, 7], ours.x[:, 8], label="auvtrack alos3d")
    if ref is not None:
        a1.plot(ref["y"], ref["x"], "--", label=f"MSS ({ref_kin})")
        a2.plot(ref["y"], ref["z"], "--", label=f"MSS ({ref_kin})")
    a1.plot(W[:, 1], W[:, 0], "rx", ms=10, label="waypoints"), a2.plot(W[:, 1], W[:, 2], "rx", ms=10)
    a1.set_aspect("equal"), a1.set_xlabel("East (m)"), a1.set_ylabel("North (m)"), a1.set_title("North-East plot (m)")
    a2.set_ylim(150, 0), a2.set_xlabel("East (m)"), a2.set_ylabel("Down (m)"), a2.set_title("Down-East plot (m)")
    for a in (a1, a2):
        a.grid(True), a.legend(loc="best")
    fig.tight_layout(), fig.savefig(out / "alos3d_path_xy.png", dpi=110), plt.close(fig)
    # path errors
    fig, axs = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for label, r in runs.items():
        axs[0].plot(r.t, r.signal("y_e"), lw=1, label=label)
        axs[1].plot(r.t, r.signal("z_e"), lw=1, label=label)
    for kin, d in mss.items():
        axs[0].plot(d["t"], d["y_e"], "k--", lw=1, label=f"MSS in Octave ({kin}, 1 s samples)")
        axs[1].plot(d["t"], d["z_e"], "k--", lw=1, label=f"MSS in Octave ({kin}, 1 s samples)")
    axs[0].set_ylabel("cross-track y_e (m)"), axs[1].set_ylabel("vertical-track z_e (m)"), axs[1].set_xlabel("time (s)")
    for a in axs:
        a.grid(True), a.legend(fontsize=7, loc="upper right")
    fig.tight_layout(), fig.savefig(out / "alos3d_errors.png", dpi=110), plt.close(fig)
    # crab angles
    fig, axs = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ac, bc = crab_angles(ours.x)
    axs[0].plot(ours.t, np.degrees(ac), lw=0.8, label="alpha_c vertical crab angle (ours)")
    axs[0].plot(ours.t, np.degrees(ours.signal("alpha_c_hat")), lw=1.5, label="alpha_c ALOS estimate (ours)")
    axs[1].plot(ours.t, np.degrees(bc), lw=0.8, label="beta_c horizontal crab angle (ours)")
    axs[1].plot(ours.t, np.degrees(ours.signal("beta_c_hat")), lw=1.5, label="beta_c ALOS estimate (ours)")
    if ref is not None:
        axs[0].plot(ref["t"], np.degrees(ref["alpha_c_hat"]), "k--", label=f"alpha_c estimate (MSS, {ref_kin})")
        axs[1].plot(ref["t"], np.degrees(ref["beta_c_hat"]), "k--", label=f"beta_c estimate (MSS, {ref_kin})")
    axs[0].set_ylabel("deg"), axs[1].set_ylabel("deg"), axs[1].set_xlabel("time (s)")
    axs[0].set_title("Vertical crab angle"), axs[1].set_title("Horizontal crab angle")
    for a in axs:
        a.grid(True), a.legend(fontsize=7, loc="best")
    fig.tight_layout(), fig.savefig(out / "alos3d_crab_angles.png", dpi=110), plt.close(fig)


if __name__ == "__main__":
    main()

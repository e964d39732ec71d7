#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""A dynamic-factor-against-speed curve from Python: the periodic orbits of the paper-fit
pair at constant load (examples/cobem2023-paperfit-orbit.yaml) followed through the drive
speed by continuation from both ends of 23-31 Hz (stable solid, unstable dashed, folds
marked), and a speed sweep up and down over it (time integration, every point's steady
window), as `scripts/main-job.sh` does with the program.

    PYTHONPATH=build/release/python python3 examples/python/dynamic_factor_vs_speed.py \
        [--from 23 --to 31] [--no-sweep] [-o doc/figures/python_dynamic_factor_speed.png]
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import geardyn  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
KEY = "drive.initial_speed_hz"


MARKED = set()


def mark(ax, x, y, style, colour, ms, name):
    """A labelled point, named in the legend once."""
    ax.plot(x, y, style, color=colour, ms=ms, label=None if name in MARKED else name)
    MARKED.add(name)


def plot_branch(ax, b, colour, name):
    t = b["table"]
    x, y, stable = t["param"], t["dynamic_factor"], t["stable"] > 0
    # solid where stable, dashed where not: one line per run of equal stability
    edges = np.flatnonzero(np.diff(stable.astype(int))) + 1
    for i, (lo, hi) in enumerate(zip(np.r_[0, edges], np.r_[edges, len(x)])):
        hi = min(hi + 1, len(x))
        ax.plot(x[lo:hi], y[lo:hi], "-" if stable[lo] else "--", color=colour, lw=1.2,
                label=name if i == 0 else None)
    for f in b["folds"]:
        mark(ax, f["param"], f["dynamic_factor"], "D", "red", 5, "fold")
    for g in b["neimark_sacker"]:
        mark(ax, g["param"], g["dynamic_factor"], "*", "orange", 8, "Neimark-Sacker")
    for g in b["period_doublings"]:
        mark(ax, g["param"], g["dynamic_factor"], "^", "purple", 6, "period doubling")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=os.path.join(HERE, "..", "cobem2023-paperfit-orbit.yaml"))
    ap.add_argument("--from", dest="a", type=float, default=23.0, help="Hz")
    ap.add_argument("--to", dest="b", type=float, default=31.0, help="Hz")
    ap.add_argument("--no-sweep", action="store_true", help="the branches only")
    ap.add_argument("-o", "--output", default="dynamic_factor_speed.png")
    args = ap.parse_args()

    case = geardyn.Case(args.case)
    up = geardyn.continue_branch(case, KEY, args.a, args.b, step=0.01, max_points=5000)
    down = geardyn.continue_branch(case, KEY, args.b, args.a, step=0.01, max_points=5000)

    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    plot_branch(ax, up, "black", f"branch from {args.a:g} Hz")
    plot_branch(ax, down, "green", f"branch from {args.b:g} Hz")
    if not args.no_sweep:
        sc = case.copy()
        sc["solver.duration"] = 3.0
        sc["output.steady_state_from"] = 2.5
        n = int(round((args.b - args.a) / 0.25)) + 1
        s = geardyn.sweep(sc, {KEY: (args.a, args.b, n)}, continuation="both", lyapunov=False)
        for branch, marker in (("up", "^"), ("down", "v")):
            rows = s["branch"] == branch
            ax.plot(s[KEY][rows], s["dynamic_factor"][rows], marker, ms=4, mfc="none",
                    color="#1f77b4" if branch == "up" else "#d62728",
                    label=f"sweep {branch} ({rows.sum()} speeds, 3 s each)")
    ax.axhline(1.0, color="grey", ls=":", lw=0.8)
    ax.set_xlabel("gear 1 speed, drive.initial_speed_hz [Hz]")
    ax.set_ylabel("dynamic factor (max mesh force / static)")
    ax.set_title("paper-fit pair at constant load: dynamic factor against speed", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output)
    print(f"{args.output}: {up['points']} + {down['points']} orbits "
          f"({len(up['folds']) + len(down['folds'])} folds), status {up['status']}/{down['status']}")


if __name__ == "__main__":
    main()

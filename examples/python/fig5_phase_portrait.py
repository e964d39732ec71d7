#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The paper's Fig. 5 from Python: the phase portrait of the driving gear's horizontal
motion y1 (m, m/s) over the steady window of the no-backlash case (examples/cobem2023.yaml,
100 s), with its Poincaré points (one per drive-torque period).

    PYTHONPATH=build/release/python python3 examples/python/fig5_phase_portrait.py \
        [--case examples/cobem2023.yaml] [--duration S] [-o doc/figures/python_fig5_phase_y1.png]

The run is held in memory (about 0.5 GB of rows for the 100 s; --duration shortens it).
"""
import argparse
import os
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import geardyn  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=os.path.join(HERE, "..", "cobem2023.yaml"))
    ap.add_argument("--duration", type=float, help="s (default: the case's, 100 s)")
    ap.add_argument("-o", "--output", default="fig5_phase_y1.png")
    args = ap.parse_args()

    case = geardyn.Case(args.case)
    if args.duration:
        case["solver.duration"] = args.duration
    t0 = time.perf_counter()
    r = geardyn.simulate(case)
    wall = time.perf_counter() - t0
    steady = r.summary["steady_state"]
    window = r["t"] >= steady["from_s"]
    y1, dy1 = r["y1"][window], r["dy1"][window]          # views of the run's rows
    pc = r.poincare

    fig, ax = plt.subplots(figsize=(8, 5.2), dpi=110)
    ax.plot(y1 * 1e6, dy1 * 1e6, lw=0.25, color="#1f3f99")
    ax.plot([], [], lw=1.5, color="#1f3f99", label="steady-state trajectory")
    ax.plot(pc["y1"] * 1e6, pc["dy1"] * 1e6, "o", ms=2.5, color="black",
            label=f"Poincaré map ({len(pc)} points, one per drive period)")
    ax.set_xlabel("$y_1$ [µm]")
    ax.set_ylabel("$dy_1/dt$ [µm/s]")
    ax.set_title(f"{os.path.basename(args.case)}: phase portrait of y1, "
                 f"{steady['from_s']:g} to {steady['to_s']:g} s (cf. paper Fig. 5)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="center", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output)
    dof = steady["dofs"]["y1"]
    print(f"{args.output}: {r.status}, {len(r)} rows in {wall:.2f} s; y1 {dof['disp_min']:.4g} .. "
          f"{dof['disp_max']:.4g} m, dy1 {dof['vel_min']:.4g} .. {dof['vel_max']:.4g} m/s")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""A uniform stream through an open channel: mass and velocity held between an inflow and an outflow.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--flow-throughs N] [--no-figures]

For each run of case.json (an inflow on one side of the domain at speed U, an outflow on the other,
fluid at rest at t = 0), over the last N flow-through times L / U of the run (default 10):

* the fluid's particle count (fluid.npy `particles`, the buffers not counted) against its mean;
* the mass that entered minus the mass that left (fluid.npy `entered_mass`, `left_mass`) against
  the throughput rho0 U H t of the window;
* the velocity of the fluid in the middle half of the channel, in every snapshot of the window,
  against (U, 0).

--check: the count within 0.5 % of its mean, in minus out within 0.5 % of the throughput, and
|u / U - 1|, |v / U| within 1 % (the bounds of the open-boundary issue). Writes open_channel.png
(the count and the mass balance against time). Needs numpy; matplotlib for the figure.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, load_runs, save_figure, _pyplot  # noqa: E402


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--flow-throughs", type=float, default=10, help="length of the window, in L / U")
    args = parser.parse_args()
    checker = Checker()
    runs = load_runs(args.runs)
    shown = []
    for run in runs:
        case = run.case
        inflow = next(b for b in case["open_boundaries"] if b["type"] == "inflow")
        speed = inflow["speed_m_s"]
        along_x = inflow["side"] in ("x_min", "x_max")
        x0, x1 = run.extent("x" if along_x else "y")
        y0, y1 = run.extent("y" if along_x else "x")
        length, height = x1 - x0, y1 - y0
        rho0 = run.rho0
        fluid = run.fluid
        t = fluid["t"]
        t_start = t[-1] - args.flow_throughs * length / speed
        print(f"{run.dir}: {run.label}, L = {length:.4g} m, H = {height:.4g} m, U = {speed:.4g} m/s, "
              f"window t = {t_start:.4g} to {t[-1]:.4g} s")
        if t_start < inflow["ramp_time_s"]:
            checker.require(False, f"{run.dir}: the window of {args.flow_throughs:g} flow-through times starts at "
                                   f"t = {t_start:.4g} s, inside the ramp (to {inflow['ramp_time_s']:g} s)")
            continue
        w = t >= t_start
        count = fluid["particles"][w].astype(float)
        mean = count.mean()
        worst_count = float(np.max(np.abs(count / mean - 1)))
        entered = fluid["entered_mass"][w] - fluid["entered_mass"][w][0]
        left = fluid["left_mass"][w] - fluid["left_mass"][w][0]
        window = t[w][-1] - t[w][0]
        throughput = rho0 * speed * height * window
        imbalance = float((entered[-1] - left[-1]) / throughput)
        print(f"  particle count: mean {mean:.1f}, largest deviation {worst_count * 100:.3f} %")
        print(f"  entered {entered[-1]:.4f} kg/m, left {left[-1]:.4f} kg/m, throughput rho0 U H t = {throughput:.4f} kg/m: "
              f"in - out = {imbalance * 100:.3f} % of it, in = {entered[-1] / throughput * 100:.3f} %")
        snapshots = np.load(os.path.join(run.dir, "snapshots.npy"))
        worst_u = worst_v = 0.0
        used = 0
        for row in snapshots:
            if row["t"] < t_start:
                continue
            _, ts, p = run.snapshot(int(row["index"]))
            f = p[p["kind"] == 0]
            s = f["x"] if along_x else f["y"]
            mid = f[(s > x0 + 0.25 * length) & (s < x0 + 0.75 * length)]
            u, v = (mid["vx"], mid["vy"]) if along_x else (mid["vy"], mid["vx"])
            direction = 1 if inflow["side"] in ("x_min", "y_min") else -1
            worst_u = max(worst_u, float(np.max(np.abs(direction * u / speed - 1))))
            worst_v = max(worst_v, float(np.max(np.abs(v / speed))))
            used += 1
        print(f"  velocity over the middle half in {used} snapshots: max |u/U - 1| = {worst_u:.2e}, "
              f"max |v/U| = {worst_v:.2e}")
        shown.append((run, t[w], count / mean - 1, (entered - left) / (rho0 * speed * height * (t[w][-1] - t[w][0]))))
        if args.check:
            checker.require(worst_count <= 0.005, f"{run.dir}: particle count within {worst_count * 100:.3f} % "
                                                   f"of its mean (bound 0.5 %)")
            checker.require(abs(imbalance) <= 0.005, f"{run.dir}: mass in - out = {imbalance * 100:.3f} % of the "
                                                      f"throughput (bound 0.5 %)")
            checker.require(used > 0, f"{run.dir}: {used} snapshots in the window")
            checker.require(worst_u <= 0.01 and worst_v <= 0.01,
                            f"{run.dir}: |u/U - 1| = {worst_u:.2e}, |v/U| = {worst_v:.2e} (bound 1e-2)")
    if not args.no_figures and shown:
        plt = _pyplot()
        if plt is not None:
            fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 5.2), sharex=True, layout="constrained")
            for run, tw, dev, balance in shown:
                a.plot(tw, 100 * dev, lw=0.8, label=run.label)
                b.plot(tw, 100 * balance, lw=0.8, label=run.label)
            for ax in (a, b):
                ax.axhline(0.5, color="k", lw=0.6, ls="--")
                ax.axhline(-0.5, color="k", lw=0.6, ls="--")
                ax.grid(alpha=0.3)
            a.set_ylabel("count / mean - 1 [%]")
            b.set_ylabel("(in - out) / throughput [%]")
            b.set_xlabel("t [s]")
            a.legend(fontsize=7)
            a.set_title("Uniform stream through an open channel")
            save_figure(plt, fig, os.path.join(shown[0][0].dir, "open_channel.png"))
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

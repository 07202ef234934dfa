#!/usr/bin/env python3
"""Compare couette_migration runs with Feng (2002): the height of the cylinder's centre against time.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--snapshot N] [--colour speed|p] [--check [bounds]]

For each run (an output folder of couette_migration; several are drawn side by side, labelled by
run.json's method and dx0) it prints y/H against the reference at every reference time the run
covers, the deviation (run - ref)/H with its maximum and RMS over those times, and how much of the
reference range the run covers. It writes
  couette_y.png                   the paper's Fig. 4: y/H against t over the reference
  couette_snapshot_NNNNNN.png     a particle snapshot (the last, or --snapshot N) coloured by speed
                                  or pressure, with the body outline
into the first run's folder (or --png / --snapshot-png) and prints their paths.

--check tests each run against bounds (defaults: the acceptance bounds of the benchmark) and exits
with status 1 and a message naming every violation, including a run that does not reach --until:
  |y - y_ref| / H within --tol (0.03) at every reference time up to --until (default: the last
  reference time, 69.8 s)
  |y(--until) / H - 0.5| within --final-tol (0.005): the final height is on the centreline
A bound 'off' skips that check. Needs numpy; matplotlib for the figures.
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import (Checker, Comparison, load_reference_csv, load_runs, parse_bound,  # noqa: E402
                     plot_against_reference, plot_snapshots, print_comparison)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="output folders of couette_migration")
    parser.add_argument("--png", default=None, help="height figure (default: RUN_DIR/couette_y.png of the first run)")
    parser.add_argument("--snapshot", type=int, default=None, help="snapshot index to draw (default: the last; "
                        "negative counts from the end)")
    parser.add_argument("--colour", choices=["speed", "p"], default="speed", help="colour particles by speed or pressure")
    parser.add_argument("--snapshot-png", default=None,
                        help="snapshot figure (default: RUN_DIR/couette_snapshot_NNNNNN.png of the first run)")
    parser.add_argument("--no-figures", action="store_true", help="write no PNG")
    parser.add_argument("--check", action="store_true", help="exit 1 unless every run meets the bounds below")
    parser.add_argument("--tol", type=parse_bound, default=0.03,
                        help="bound on |y - y_ref| / H at every reference time up to --until ('off' to skip)")
    parser.add_argument("--until", type=float, default=None,
                        help="the checks cover reference times up to this time, which the run must reach [s] "
                        "(default: the last reference time)")
    parser.add_argument("--final-tol", type=parse_bound, default=0.005,
                        help="bound on |y(--until) / H - 0.5| ('off' to skip)")
    args = parser.parse_args()

    t_ref, y_ref = load_reference_csv(os.path.join(HERE, "reference_feng2002_y.csv"))
    until = args.until if args.until is not None else float(t_ref[-1])
    runs = load_runs(args.runs)
    checker = Checker()
    summary = []
    for run in runs:
        b = run.bodies
        height = run.length("y")
        c = Comparison(t_ref, y_ref, b["t"], b["y"], lambda run_y, ref_y: (run_y - ref_y) / height)
        print(f"{run.dir}: {run.label}, status {run.meta['status']}, t reached {b['t'][-1]:.4g} s")
        print_comparison(c, "  t [s]   y/H run   y/H ref   (run - ref)/H",
                         lambda t, y, yr, d: f"{t:6.2f}   {y / height:7.4f}   {yr / height:7.4f}   {d:+.4f}")
        print("  " + c.summary_text("|run - ref| / H"))
        print(f"  final y/H = {b['y'][-1] / height:.4f} at t = {b['t'][-1]:.4g} s, final omega = "
              f"{b['omega'][-1]:.4f} rad/s")
        summary.append((run.label, c, b["y"][-1] / height))

        if args.check and checker.covers(run, until, "the height checks (--until)"):
            if args.tol is not None:
                checked = (t_ref <= until) & (t_ref >= b["t"][0])
                dev = (np.interp(t_ref[checked], b["t"], b["y"]) - y_ref[checked]) / height
                worst = int(np.argmax(np.abs(dev))) if len(dev) else None
                checker.require(len(dev) > 0 and np.all(np.abs(dev) <= args.tol),
                                f"{run.dir}: |y - y_ref| / H at the {len(dev)} reference times up to {until:g} s: "
                                + (f"max {abs(dev[worst]):.4f} at t = {t_ref[checked][worst]:.4g} s"
                                   if worst is not None else "no reference time") + f" (bound {args.tol:g})")
            if args.final_tol is not None:
                final = float(np.interp(until, b["t"], b["y"])) / height
                checker.require(abs(final - 0.5) <= args.final_tol,
                                f"{run.dir}: y/H = {final:.4f} at t = {until:g} s, {final - 0.5:+.4f} from the "
                                f"centreline (bound {args.final_tol:g})")

    if len(runs) > 1:
        print("summary: run | reference times covered | max, rms |run - ref| / H | final y/H")
        for label, c, final in summary:
            print(f"  {label}: {c.n_covered}/{c.n_total} ({c.fraction:.0%} of the range) | {c.max:.4f}, {c.rms:.4f} | "
                  f"{final:.4f}")

    if not args.no_figures:
        height = runs[0].length("y")
        written = [plot_against_reference((t_ref, y_ref / height), "Feng 2002",
                                          [(r.label, r.t, r.bodies["y"] / r.length("y")) for r in runs],
                                          "t [s]", "y / H", args.png or os.path.join(runs[0].dir, "couette_y.png"),
                                          "Couette migration: height of the centre (paper Fig. 4)")]
        index = runs[0].snapshot(args.snapshot)[0]
        written.append(plot_snapshots(runs, args.snapshot, args.colour, args.snapshot_png or os.path.join(
            runs[0].dir, f"couette_snapshot_{index:06d}.png"), period_x=runs[0].period("x")))
        for path in written:
            if path:
                print(f"wrote {path}")
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

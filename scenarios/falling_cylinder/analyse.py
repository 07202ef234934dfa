#!/usr/bin/env python3
"""Compare falling_cylinder runs with Glowinski et al. (2001): the cylinder's fall velocity against time.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--snapshot N] [--colour speed|p] [--check [bounds]]

For each run (an output folder of falling_cylinder; several are drawn side by side, labelled by
run.json's method and dx0) it prints v(t) against the reference at every reference time the run
covers, the relative deviation's maximum and RMS over those times, how much of the reference range
the run covers, and the peak fall speed against 0.05575 m/s. It writes
  falling_v.png                   the paper's Fig. 6: v against t over the reference
  falling_snapshot_NNNNNN.png     a particle snapshot (the last, or --snapshot N) coloured by speed
                                  or pressure, with the body outline
into the first run's folder (or --png / --snapshot-png) and prints their paths.

--check tests each run against bounds (defaults: the acceptance bounds of the benchmark) and exits
with status 1 and a message naming every violation, including a run that does not reach a time a
check needs:
  peak fall speed within --peak-tol (0.03) of 0.05575 m/s; the run must reach --peak-time
  (default 0.523 s, the time of the reference maximum)
  v within --v-tol (0.05) of the reference at every time of --times (0.1,0.2,0.3 s), relative to
  the reference velocity (linearly interpolated between its points)
A bound 'off' skips that check. Needs numpy; matplotlib for the figures.
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import (Checker, Comparison, load_reference_csv, load_runs, parse_bound, parse_times,  # noqa: E402
                     plot_against_reference, plot_snapshots, print_comparison)

REFERENCE_MAX_SPEED = 0.05575  # m/s, Glowinski et al. 2001 (reference file summary)


def relative(run, ref):
    return (run - ref) / np.abs(ref)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="output folders of falling_cylinder")
    parser.add_argument("--png", default=None, help="velocity figure (default: RUN_DIR/falling_v.png of the first run)")
    parser.add_argument("--snapshot", type=int, default=None, help="snapshot index to draw (default: the last; "
                        "negative counts from the end)")
    parser.add_argument("--colour", choices=["speed", "p"], default="speed", help="colour particles by speed or pressure")
    parser.add_argument("--snapshot-png", default=None,
                        help="snapshot figure (default: RUN_DIR/falling_snapshot_NNNNNN.png of the first run)")
    parser.add_argument("--no-figures", action="store_true", help="write no PNG")
    parser.add_argument("--check", action="store_true", help="exit 1 unless every run meets the bounds below")
    parser.add_argument("--peak-tol", type=parse_bound, default=0.03,
                        help="peak fall speed: relative bound on |peak - 0.05575| / 0.05575 ('off' to skip)")
    parser.add_argument("--peak-time", type=float, default=None,
                        help="time the run must reach for the peak check [s] (default: time of the reference maximum)")
    parser.add_argument("--v-tol", type=parse_bound, default=0.05,
                        help="relative bound on |v - v_ref| / |v_ref| at the --times ('off' to skip)")
    parser.add_argument("--times", type=parse_times, default=[0.1, 0.2, 0.3],
                        help="comma-separated check times for --v-tol [s]")
    args = parser.parse_args()

    t_ref, v_ref = load_reference_csv(os.path.join(HERE, "reference_glowinski2001_v.csv"))
    peak_time = args.peak_time if args.peak_time is not None else float(t_ref[np.argmax(np.abs(v_ref))])
    runs = load_runs(args.runs)
    checker = Checker()
    summary = []
    for run in runs:
        b = run.bodies
        c = Comparison(t_ref, v_ref, b["t"], b["vy"], relative)
        print(f"{run.dir}: {run.label}, status {run.meta['status']}, t reached {b['t'][-1]:.4g} s")
        print_comparison(c, "  t [s]   v run [m/s]   v ref [m/s]   (run - ref)/|ref|",
                         lambda t, v, vr, d: f"{t:6.3f}   {v:+.5f}      {vr:+.5f}      {d:+.4f}")
        peak = float(np.max(-b["vy"]))
        peak_dev = (peak - REFERENCE_MAX_SPEED) / REFERENCE_MAX_SPEED
        print("  " + c.summary_text("|(run - ref)/ref|"))
        print(f"  peak fall speed {peak:.5f} m/s ({peak_dev:+.2%} of {REFERENCE_MAX_SPEED}), max |omega| "
              f"{np.max(np.abs(b['omega'])):.3g} rad/s, max |x - x0| {np.max(np.abs(b['x'] - b['x'][0])):.3g} m")
        summary.append((run.label, c, peak_dev))

        if args.check:
            if args.peak_tol is not None and checker.covers(run, peak_time, "the peak-speed check (reference maximum)"):
                checker.require(abs(peak_dev) <= args.peak_tol,
                                f"{run.dir}: peak fall speed {peak:.5f} m/s is {peak_dev:+.2%} of "
                                f"{REFERENCE_MAX_SPEED} m/s (bound {args.peak_tol:.2%})")
            if args.v_tol is not None:
                for t in args.times:
                    if not checker.covers(run, t, "the velocity check"):
                        continue
                    if not t_ref[0] <= t <= t_ref[-1]:
                        checker.require(False, f"{run.dir}: check time {t:g} s is outside the reference "
                                        f"({t_ref[0]:.4g} to {t_ref[-1]:.4g} s)")
                        continue
                    v, vr = np.interp(t, b["t"], b["vy"]), np.interp(t, t_ref, v_ref)
                    d = relative(v, vr)
                    checker.require(abs(d) <= args.v_tol, f"{run.dir}: v({t:g} s) = {v:+.5f} m/s against "
                                    f"{vr:+.5f} m/s: {d:+.2%} (bound {args.v_tol:.2%})")

    if len(runs) > 1:
        print("summary: run | reference times covered | max, rms |(run - ref)/ref| | peak speed against reference")
        for label, c, peak_dev in summary:
            print(f"  {label}: {c.n_covered}/{c.n_total} ({c.fraction:.0%} of the range) | {c.max:.4f}, {c.rms:.4f} | "
                  f"{peak_dev:+.2%}")

    if not args.no_figures:
        written = [plot_against_reference((t_ref, v_ref), "Glowinski et al. 2001",
                                          [(r.label, r.t, r.bodies["vy"]) for r in runs], "t [s]", "v_y [m/s]",
                                          args.png or os.path.join(runs[0].dir, "falling_v.png"),
                                          "Falling cylinder: fall velocity (paper Fig. 6)")]
        index = runs[0].snapshot(args.snapshot)[0]
        written.append(plot_snapshots(runs, args.snapshot, args.colour, args.snapshot_png or os.path.join(
            runs[0].dir, f"falling_snapshot_{index:06d}.png")))
        for path in written:
            if path:
                print(f"wrote {path}")
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

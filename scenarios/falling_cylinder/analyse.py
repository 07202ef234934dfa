#!/usr/bin/env python3
"""Compare falling_cylinder runs with Glowinski et al. (2001): the cylinder's fall velocity against time.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--png FILE]
Reads RUN_DIR/bodies.npy and RUN_DIR/run.json, prints v(t) against the reference at every reference
time the run reached (relative deviation), the maximum fall speed against 0.05575 m/s, and writes a
figure like the paper's Fig. 6. Needs numpy (and matplotlib for the figure).
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import load_reference_csv, load_run, plot_against_reference  # noqa: E402
REFERENCE_MAX_SPEED = 0.05575  # m/s, Glowinski et al. 2001 (reference file summary)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="output folders of falling_cylinder")
    parser.add_argument("--png", default=None, help="figure to write (default: RUN_DIR/falling_v.png of the first run)")
    args = parser.parse_args()

    t_ref, v_ref = load_reference_csv(os.path.join(HERE, "reference_glowinski2001_v.csv"))
    curves = []
    for run in args.runs:
        meta, b, label = load_run(run)
        reached = t_ref <= b["t"][-1]
        v_run = np.interp(t_ref[reached], b["t"], b["vy"])
        rel = (v_run - v_ref[reached]) / np.abs(v_ref[reached])
        print(f"{run}: {label}, status {meta['status']}, t reached {b['t'][-1]:.3f} s")
        print("   t [s]   v run [m/s]   v ref [m/s]   (run - ref)/|ref|")
        for t, v, vr, r in zip(t_ref[reached], v_run, v_ref[reached], rel):
            print(f"  {t:6.3f}   {v:+.5f}      {vr:+.5f}      {r:+.4f}")
        peak = np.max(-b["vy"])
        print(f"  max fall speed {peak:.5f} m/s ({(peak - REFERENCE_MAX_SPEED) / REFERENCE_MAX_SPEED:+.2%} of "
              f"{REFERENCE_MAX_SPEED}), max |omega| {np.max(np.abs(b['omega'])):.3g} rad/s, "
              f"max |x - x0| {np.max(np.abs(b['x'] - b['x'][0])):.3g} m")
        curves.append((label, b["t"], b["vy"]))

    out = args.png or os.path.join(args.runs[0], "falling_v.png")
    if plot_against_reference((t_ref, v_ref), "Glowinski et al. 2001", [(c[0], c[1], c[2]) for c in curves], "t [s]", "v_y [m/s]", out):
        print(f"wrote {out}")
    else:
        print("matplotlib not available: no figure", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

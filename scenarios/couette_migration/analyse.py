#!/usr/bin/env python3
"""Compare couette_migration runs with Feng (2002): the height of the cylinder's centre against time.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--png FILE]
Reads RUN_DIR/bodies.npy and RUN_DIR/run.json, prints the deviation from the reference at every
reference time (as a fraction of the channel height H) and writes a figure like the paper's Fig. 4.
Needs numpy (and matplotlib for the figure).
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import load_reference_csv, load_run, plot_against_reference  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="output folders of couette_migration")
    parser.add_argument("--png", default=None, help="figure to write (default: RUN_DIR/couette_y.png of the first run)")
    args = parser.parse_args()

    t_ref, y_ref = load_reference_csv(os.path.join(HERE, "reference_feng2002_y.csv"))
    curves = []
    for run in args.runs:
        meta, b, label = load_run(run)
        height = meta["parameters"]["height_m"]
        reached = t_ref <= b["t"][-1]
        dev = (np.interp(t_ref[reached], b["t"], b["y"]) - y_ref[reached]) / height
        print(f"{run}: {label}, status {meta['status']}, t_end reached {b['t'][-1]:.2f} s")
        print("   t [s]   y/H run   y/H ref   (run - ref)/H")
        for t, d, yr in zip(t_ref[reached], dev, y_ref[reached]):
            print(f"  {t:6.2f}   {yr / height + d:7.4f}   {yr / height:7.4f}   {d:+.4f}")
        if len(dev):
            print(f"  max |dev| = {np.max(np.abs(dev)):.4f} H, rms = {np.sqrt(np.mean(dev ** 2)):.4f} H, "
                  f"final y/H = {b['y'][-1] / height:.4f}, final omega = {b['omega'][-1]:.4f} rad/s")
        curves.append((label, b["t"], b["y"] / height, height))

    out = args.png or os.path.join(args.runs[0], "couette_y.png")
    if plot_against_reference((t_ref, y_ref / curves[0][3]), "Feng 2002", [(c[0], c[1], c[2]) for c in curves], "t [s]", "y / H", out):
        print(f"wrote {out}")
    else:
        print("matplotlib not available: no figure", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

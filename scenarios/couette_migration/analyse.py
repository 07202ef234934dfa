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
from results import load_reference_csv, load_run  # noqa: E402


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

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not available: no figure", file=sys.stderr)
        return 0
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t_ref, y_ref / curves[0][3], "ko", mfc="none", label="Feng 2002")
    for label, t, y, _ in curves:
        ax.plot(t, y, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("y / H")
    ax.legend()
    ax.grid(alpha=0.3)
    out = args.png or os.path.join(args.runs[0], "couette_y.png")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

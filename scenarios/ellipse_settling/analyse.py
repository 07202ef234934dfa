#!/usr/bin/env python3
"""Compare an ellipse settling in a channel with Xia et al. (2009).

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--speed-tol T] [--angle-tol DEG]
                  [--excursion-tol E] [--no-figures]

For each run (an output folder of case.json: bodies[0] an ellipse released on the centreline of a
closed channel) the script prints, against the digitised curves of Xia et al. (2009) in this
folder (each file's header gives its source and set-up):
  * the terminal speed, the mean fall speed over t = 0.6-0.95 s (the reference's plateau,
    1.29-1.30 cm/s), and v(t) against the reference at its times;
  * the orientation of the major axis theta (folded to (-90, 90] degrees) at the end of the run
    (case.json: at rest on the bottom; the reference ends at theta = 0 within 1.4 degrees), and
    theta / pi against the reference as a function of height;
  * the largest lateral excursion from the centreline, max |x - x0| / a, against the
    reference's 0.516 a, and x / a against height.
It writes ellipse_settling.png (v against t; x / a and theta / pi against the height y / a).

--check: terminal speed within --speed-tol
(relative, default 0.05) of the reference plateau; |theta| at the end of the completed run
below --angle-tol (default 2 degrees); the largest excursion within
--excursion-tol (relative, default 0.10) of the reference's. The reference is digitised from a
figure ("a few % of axis range", its header says), so bounds tighter than these would test the
digitisation.
Needs numpy; matplotlib for the figure.
"""
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, load_reference_csv, load_runs, parse_bound, save_figure, _pyplot  # noqa: E402

PLATEAU = (0.6, 0.95)  # s, the window of the reference's terminal speed


def reference(name):
    return load_reference_csv(os.path.join(HERE, f"reference_xia2009_{name}.csv"))


def folded_degrees(theta):
    """The major axis' angle to the horizontal in (-90, 90] degrees (an axis, not a vector)."""
    d = np.degrees(theta) % 180.0
    return np.where(d > 90.0, d - 180.0, d)


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--speed-tol", type=parse_bound, default=0.05)
    parser.add_argument("--angle-tol", type=parse_bound, default=2.0)
    parser.add_argument("--excursion-tol", type=parse_bound, default=0.10)
    args = parser.parse_args()
    checker = Checker()
    runs = load_runs(args.runs)
    t_ref, v_ref = reference("settling_velocity")           # s, cm/s
    y_lat, x_lat = reference("lateral_position")              # y / a, x / a
    y_ori, th_ori = reference("orientation")                  # y / a, theta / pi
    plateau_ref = -np.mean(v_ref[(t_ref >= PLATEAU[0]) & (t_ref <= PLATEAU[1])])
    excursion_ref = float(np.max(np.abs(x_lat - 2.0)))
    curves = []
    for run in runs:
        shape = run.case["bodies"][0]["shape"]
        a = 2 * max(shape["semi_axes_m"])                      # the full major axis
        b = run.bodies
        t, v = b["t"], b["vy"] * 100                           # cm/s
        x0 = run.case["bodies"][0]["position_m"][0]
        y_over_a = (b["y"] - run.extent("y")[0]) / a
        window = (t >= PLATEAU[0]) & (t <= PLATEAU[1])
        terminal = float(-np.mean(v[window])) if np.any(window) else None
        excursion = float(np.max(np.abs(b["x"] - x0)) / a)
        angle = folded_degrees(b["theta"])
        k_end = len(t) - 1
        angle_end = float(angle[k_end])
        print(f"{run.dir}: {run.label}, minor semi-axis / dx0 = {min(shape['semi_axes_m']) / run.dx0:.3g}, "
              f"to t = {t[-1]:.3f} s, y = {y_over_a[-1]:.2f} a ({run.meta['status']})")
        if terminal is None:
            print(f"  terminal speed: the run does not reach t = {PLATEAU[0]} s")
        else:
            print(f"  terminal speed {terminal:.4f} cm/s (mean over t = {PLATEAU[0]}-{PLATEAU[1]} s; reference "
                  f"{plateau_ref:.4f}: {terminal / plateau_ref - 1:+.1%})")
        covered = t_ref <= t[-1]
        dev = np.interp(t_ref[covered], t, v) - v_ref[covered]
        print(f"  v against the reference at {covered.sum()} of {len(t_ref)} times: max |run - ref| = "
              f"{np.max(np.abs(dev)):.3f} cm/s")
        print(f"  theta at the end, y = {y_over_a[k_end]:.2f} a (t = {t[k_end]:.3f} s): {angle_end:+.2f} degrees; "
              f"largest excursion {excursion:.3f} a (reference {excursion_ref:.3f} a: "
              f"{excursion / excursion_ref - 1:+.1%})")
        curves.append((run, t, v, y_over_a, b["x"] / a, angle / 180.0))
        if args.check:
            if args.speed_tol is not None:
                checker.require(terminal is not None and abs(terminal / plateau_ref - 1) <= args.speed_tol,
                                f"{run.dir}: terminal speed {terminal} cm/s against {plateau_ref:.4f} "
                                f"(bound {args.speed_tol:.0%})")
            if args.angle_tol is not None:
                checker.require(run.meta["status"] == "completed",
                                f"{run.dir}: the final angle needs the completed run (status {run.meta['status']})")
                checker.require(abs(angle_end) <= args.angle_tol,
                                f"{run.dir}: final |theta| = {abs(angle_end):.2f} degrees "
                                f"(bound {args.angle_tol:g})")
            if args.excursion_tol is not None:
                checker.require(abs(excursion / excursion_ref - 1) <= args.excursion_tol,
                                f"{run.dir}: largest excursion {excursion:.3f} a against {excursion_ref:.3f} a "
                                f"(bound {args.excursion_tol:.0%})")

    if not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), layout="constrained")
            axes[0].plot(t_ref, v_ref, "ko", ms=3, mfc="none", label="Xia et al. 2009")
            axes[1].plot(y_lat, x_lat, "ko", ms=3, mfc="none", label="Xia et al. 2009")
            axes[2].plot(y_ori, th_ori, "ko", ms=3, mfc="none", label="Xia et al. 2009")
            for run, t, v, ya, xa, th in curves:
                axes[0].plot(t, v, label=run.label)
                axes[1].plot(ya, xa, label=run.label)
                axes[2].plot(ya, th, label=run.label)
            axes[0].set_xlabel("t [s]")
            axes[0].set_ylabel("v [cm/s]")
            for ax in axes[1:]:
                ax.set_xlabel("y / a")
                ax.invert_xaxis()
            axes[1].set_ylabel("x / a")
            axes[2].set_ylabel("theta / pi")
            for ax in axes:
                ax.grid(alpha=0.3)
            axes[0].legend(fontsize=8)
            fig.suptitle("Ellipse settling in a channel (Xia et al. 2009)")
            save_figure(plt, fig, os.path.join(runs[0].dir, "ellipse_settling.png"))
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

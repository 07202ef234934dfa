#!/usr/bin/env python3
"""Resolution and sound-speed study of the Couette migration against Feng (2002).

Usage: convergence.py RUN_DIR [RUN_DIR ...] [--png PREFIX] [--check]

The runs (output folders of the couette_migration case at several dx0 and sound speeds c, either
method; for the immersed boundary every marker retraction, spacing and sweep count is a group of
its own) are grouped by method and c, and by method and dx0. For each group it prints, per run,
the largest |y - y_ref| / H over the reference times the run covers, (y - y_ref) / H at each
reference time, and the body's oscillation about its trend over the last --trend-window seconds
(the peak-to-peak of y minus a quadratic fit, / H); and
  - over dx0 (at least three spacings): the Richardson-extrapolated y at each reference time from
    the three finest (Celik et al. 2008, scenarios/common/convergence.py) with its observed order,
    where the three converge monotonically with an order of at least 0.5 (elsewhere none), and
    the extrapolated curve's largest deviation from Feng's;
  - over c (at least three sound speeds): the same in 1 / c.

Figures (into the first run's folder unless --png gives the prefix):
  couette_deviation.png   (y - y_ref) / H against t, every run, and the extrapolated curves

--check (issue bounds; 'off' skips one): the finest run of each (method, c) group within --tol
(0.01 H) of Feng at every reference time, and its oscillation about the trend within
--trend-tol (0.001 H); the finest run must reach the last reference time.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from convergence import Extrapolation, extrapolate_rows, solid_label, study_groups  # noqa: E402
from results import (Checker, _pyplot, analysis_parser, load_reference_csv, load_runs, parse_bound,  # noqa: E402
                     save_figure)


class Measured:
    """A run's height against Feng's at the reference times it covers, and its oscillation about
    a quadratic trend over its last `window` seconds."""

    def __init__(self, run, t_ref, y_ref, window):
        b = run.bodies
        self.run, self.dx0, self.method = run, run.dx0, solid_label(run.case)
        self.c = run.case["fluid"]["sound_speed_m_s"]
        self.height = run.length("y")
        self.t_end = float(b["t"][-1])
        covered = (t_ref >= b["t"][0]) & (t_ref <= self.t_end)
        self.t = t_ref[covered]
        self.y = {float(t): float(v) for t, v in zip(self.t, np.interp(self.t, b["t"], b["y"]) / self.height)}
        self.ref = {float(t): float(v) / self.height for t, v in zip(t_ref, y_ref)}
        self.dev = np.array([self.y[t] - self.ref[t] for t in self.y])
        self.worst = int(np.argmax(np.abs(self.dev))) if len(self.dev) else None
        late = b["t"] >= self.t_end - window
        self.about_trend = float("nan")
        if late.sum() >= 4 and self.t_end >= window:
            t, y = b["t"][late], b["y"][late] / self.height
            residual = y - np.polyval(np.polyfit(t - t[0], y, 2), t - t[0])
            self.about_trend = float(residual.max() - residual.min())

    def y_at(self, t):
        return self.y.get(t, float("nan"))

    def worst_text(self):
        if self.worst is None:
            return "no reference time covered"
        return f"{abs(self.dev[self.worst]):.4f} H at {self.t[self.worst]:.2f} s"


def study(title, rows, key, t_ref):
    """Prints one group's table; returns the extrapolated curve {t: Extrapolation} (may be empty)."""
    print(f"\n{title}")
    print("  dx0 [m]     H/dx0   c [m/s]  t reached  max |y - y_ref| / H   about the trend / H")
    for r in rows:
        print(f"  {r.dx0:.4e}  {r.height / r.dx0:5.1f}  {r.c:7.3f}   {r.t_end:7.2f}    {r.worst_text():20s}  "
              f"{r.about_trend:.5f}")
    times = [float(t) for t in t_ref]
    print("  (y - y_ref) / H at t [s] = " + " ".join(f"{t:6.2f}" for t in times))
    for r in rows:
        print(f"    dx0 = {r.dx0:.4g}, c = {r.c:g}: " + " ".join(
            f"{r.y_at(t) - r.ref[t]:+.4f}" if np.isfinite(r.y_at(t)) else "    --" for t in times))
    curve = {}
    for t in times:
        e = extrapolate_rows(rows, key, lambda r, t=t: r.y_at(t))
        if e is not None and e.usable:  # monotone, and an observed order of at least 0.5
            curve[t] = e
    if curve:
        ref = rows[0].ref
        dev = {t: e.value - ref[t] for t, e in curve.items()}
        worst = max(dev, key=lambda t: abs(dev[t]))
        print("    extrapolated:     " + " ".join(f"{dev[t]:+.4f}" if t in dev else "    --" for t in times))
        print("    observed order:   " + " ".join(f"{curve[t].order:6.2f}" if t in curve else "    --" for t in times))
        print(f"  extrapolated curve: max |y - y_ref| / H = {abs(dev[worst]):.4f} at {worst:.2f} s; extrapolated "
              f"at {len(curve)} reference times (monotone, observed order >= {Extrapolation.min_order})")
    return curve


def plot(groups, curves, prefix):
    plt = _pyplot()
    if plt is None:
        return
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    for k, (name, rows) in enumerate(groups.items()):
        for j, r in enumerate(rows):
            ax.plot(r.t, r.dev, "-o", ms=3, color=f"C{k}", alpha=0.35 + 0.65 * (j + 1) / len(rows),
                    label=f"{name}, dx0 = {r.dx0:.3g} m")
        curve = curves.get(name, {})
        if curve:
            ref = rows[0].ref
            t = sorted(curve)
            ax.plot(t, [curve[s].value - ref[s] for s in t], "--", color=f"C{k}", lw=2, label=f"{name}: extrapolated")
    ax.axhspan(-0.01, 0.01, color="k", alpha=0.1, label="within 0.01 H")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("(y - y_ref) / H")
    ax.set_title("Couette migration: deviation from Feng (2002) at the reference times")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    save_figure(plt, fig, prefix + "couette_deviation.png")


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--tol", type=parse_bound, default=0.01, help="bound on the finest run's |y - y_ref| / H")
    parser.add_argument("--trend-tol", type=parse_bound, default=0.001,
                        help="bound on the finest run's oscillation about its quadratic trend / H")
    parser.add_argument("--trend-window", type=float, default=10.0, help="the window of the trend fit [s]")
    parser.add_argument("--png", default=None, help="prefix of the figures (default: the first run's folder)")
    args = parser.parse_args()

    t_ref, y_ref = load_reference_csv(os.path.join(HERE, "reference_feng2002_y.csv"))
    measured = [Measured(r, t_ref, y_ref, args.trend_window) for r in load_runs(args.runs)]
    checker = Checker()

    by_resolution, by_sound_speed = study_groups(measured)
    curves = {}
    for name, rows in by_resolution.items():
        curves[name] = study(f"{name}: over dx0", rows, lambda r: r.dx0, t_ref)
        finest = min(rows, key=lambda r: r.dx0)
        if not args.check:
            continue
        where = f"{name}, dx0 = {finest.dx0:.4g} m"
        if finest.t_end < t_ref[-1]:
            checker.require(False, f"{where}: the run ends at {finest.t_end:.2f} s, before the reference's last "
                            f"time {t_ref[-1]:.2f} s")
        if args.tol is not None and finest.worst is not None:
            checker.require(abs(finest.dev[finest.worst]) <= args.tol,
                            f"{where}: max |y - y_ref| / H = {finest.worst_text()} (bound {args.tol:g})")
        if args.trend_tol is not None:
            checker.require(finest.about_trend <= args.trend_tol,
                            f"{where}: oscillation about the trend over the last {args.trend_window:g} s "
                            f"{finest.about_trend:.5f} H (bound {args.trend_tol:g})")

    for name, rows in by_sound_speed.items():
        study(f"{name}: over the sound speed (extrapolated in 1 / c)", rows, lambda r: 1.0 / r.c, t_ref)

    if not args.no_figures:
        prefix = args.png if args.png is not None else os.path.join(measured[0].run.dir, "")
        plot(by_resolution, curves, prefix)
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

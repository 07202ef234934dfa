#!/usr/bin/env python3
"""Resolution and sound-speed study of the falling cylinder against Glowinski et al. (2001).

Usage: convergence.py RUN_DIR [RUN_DIR ...] [--times T1,T2,...] [--from T] [--to T] [--landing T]
                      [--png PATH] [--check]

The runs (output folders of the falling_cylinder case at several dx0 and sound speeds c, either
method) are grouped by run.json's method and c, and by method and dx0. For each group it prints
the peak fall speed and the fall speed at --times (default 0.05, 0.1, 0.2, 0.3 s), each against
the reference as (run - ref) / ref of the fall speed -v (positive: the run falls faster), and
  - over dx0 (at least three spacings): the observed order and the Richardson-extrapolated value
    of each quantity from the three finest (Celik et al. 2008, scenarios/common/convergence.py;
    none where the convergence is oscillatory or of an observed order below 0.5);
  - over c (at least three sound speeds): the same in 1 / c, i.e. the incompressible limit.
It also prints, for the finest run of each (method, c) group, the worst deviation over every
reference time from --from (0.05 s) to --to (default: the last), and where it is.

--landing T: for every run, each reference time from T on compared twice: at the same time, and
at the same gap to the bottom wall, the reference's gap taken from its velocity integrated from
rest at the run's start height (the digitised curve's error accumulates in that integral: a 1 %
error of the plateau speed is 0.4 mm, a third of R, by the landing). A run that is ahead in its
fall meets the wall earlier: the two comparisons tell a lead in position from a different
deceleration at the same gap. It also prints the run's fall distance beside that integral and
beside a second, particle-method record of the centre's height (reference_zhang2019_y.csv).

Figures (into the first run's folder unless --png gives the prefix):
  falling_convergence.png   peak and v(t_k) deviations against dx0, with the extrapolated values
  falling_deviation.png     (run - ref) / ref of the fall speed against t, every run

--check (issue bounds; 'off' skips one): the extrapolated peak within --peak-tol (0.01) of
0.05575 m/s for every (method, c) group with three spacings, and the finest run of each such group
within --v-tol (0.03) of the reference at every reference time from --from to --to.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from convergence import extrapolate_rows, solid_label, study_groups  # noqa: E402
from results import (Checker, _pyplot, analysis_parser, load_reference_csv, load_runs, parse_bound,  # noqa: E402
                     parse_times, save_figure)

REFERENCE_MAX_SPEED = 0.05575  # m/s, Glowinski et al. 2001 (reference file summary)


def sound_speed(run):
    return run.case["fluid"]["sound_speed_m_s"]


class Measured:
    """A run's fall speed -v at the check times and its peak, relative to the reference."""

    def __init__(self, run, times, t_ref, v_ref):
        b = run.bodies
        self.run, self.dx0, self.c, self.method = run, run.dx0, sound_speed(run), solid_label(run.case)
        self.t_end = float(b["t"][-1])
        self.speed_series = -b["vy"]  # fall speed
        self.speed = {t: float(-np.interp(t, b["t"], b["vy"])) if t <= self.t_end else float("nan") for t in times}
        self.ref = {t: float(-np.interp(t, t_ref, v_ref)) for t in times}
        self.peak = float(np.max(-b["vy"]))
        self.peak_time = float(b["t"][np.argmax(-b["vy"])])
        self.reaches_peak = self.t_end >= float(t_ref[np.argmax(-v_ref)])
        self.y, self.t = b["y"], b["t"]
        self.radius = run.case["bodies"][0]["shape"]["radius_m"]
        self.y0 = run.case["bodies"][0]["position_m"][1]
        covered = (t_ref >= b["t"][0]) & (t_ref <= self.t_end)
        self.t_cmp = t_ref[covered]
        self.dev_cmp = (-np.interp(self.t_cmp, b["t"], b["vy"]) + v_ref[covered]) / -v_ref[covered]

    def dev(self, t):
        return (self.speed[t] - self.ref[t]) / self.ref[t]

    def peak_dev(self):
        return (self.peak - REFERENCE_MAX_SPEED) / REFERENCE_MAX_SPEED


def study(title, rows, key, times, ref_at):
    """Prints one group's table and extrapolations; returns {quantity: Extrapolation or None}."""
    print(f"\n{title}")
    print("  dx0 [m]    c [m/s]  t reached  peak [m/s] (dev)      " + "  ".join(f"v({t:g} s) dev" for t in times))
    for r in rows:
        peak = f"{r.peak:.5f} ({r.peak_dev():+.2%})" if r.reaches_peak else "not reached       "
        cells = "  ".join(f"{r.dev(t):+10.2%}" if np.isfinite(r.speed[t]) else "        --" for t in times)
        print(f"  {r.dx0:.3e}  {r.c:6.2f}   {r.t_end:7.3f}    {peak}  {cells}")
    out = {"peak": extrapolate_rows([r for r in rows if r.reaches_peak], key, lambda r: r.peak)}
    for t in times:
        out[t] = extrapolate_rows(rows, key, lambda r, t=t: r.speed[t])
    if any(e is not None for e in out.values()):
        def against(e, ref, name):  # only an extrapolation is compared with the reference
            return f"; against {name} {(e.value - ref) / ref:+.2%}" if e.usable else ""

        e = out["peak"]
        if e is not None:
            print(f"  peak: {e.text('{:.5f}')}{against(e, REFERENCE_MAX_SPEED, 'Glowinski')}")
        for t in times:
            e = out[t]
            if e is not None:
                print(f"  v({t:g} s): {e.text('{:.5f}')}{against(e, ref_at[t], 'the reference')}")
    return out


def reference_height(t_ref, v_ref, y0, t):
    """The reference cylinder's centre height at times t: its velocity (linear between the points, from
    rest at t = 0) integrated from y0."""
    tt = np.concatenate([[0.0], t_ref])
    vv = np.concatenate([[0.0], v_ref])
    fine = np.linspace(0.0, tt[-1], 20001)
    vf = np.interp(fine, tt, vv)
    y = y0 + np.concatenate([[0.0], np.cumsum(0.5 * (vf[1:] + vf[:-1]) * np.diff(fine))])
    return np.interp(t, fine, y)


def second_reference():
    """(t, y) of the cylinder's centre by a second, particle-method result (reference_zhang2019_y.csv)."""
    return load_reference_csv(os.path.join(HERE, "reference_zhang2019_y.csv"))


def landing(r, t_ref, v_ref, t_from):
    """Prints the run's landing against the reference, at the same time and at the same gap."""
    late = (t_ref >= t_from) & (t_ref <= r.t_end)
    if not late.any():
        return
    print(f"\n{r.method}, c = {r.c:g} m/s, dx0 = {r.dx0:.3g} m: landing (gaps in R, speeds against the reference)")
    print("  t [s]    ref gap  run gap  at t     at the ref's gap (the run there at t)")
    gap_run = (r.y - r.radius) / r.radius
    order = np.argsort(gap_run)
    y_ref = reference_height(t_ref, v_ref, r.y0, t_ref[late])
    for t, v, y in zip(t_ref[late], v_ref[late], y_ref):
        g = (y - r.radius) / r.radius
        v_t = np.interp(t, r.t, -np.asarray(r.speed_series))
        v_g = np.interp(g, gap_run[order], -np.asarray(r.speed_series)[order])
        t_g = np.interp(g, gap_run[order], r.t[order])
        print(f"  {t:.4f}  {g:7.3f}  {np.interp(t, r.t, gap_run):7.3f}  {(v_t - v) / v:+7.2%}  "
              f"{(v_g - v) / v:+8.2%} ({t_g:.4f} s)")
    t2, y2 = second_reference()
    late2 = (t2 >= t_from) & (t2 <= r.t_end)
    if late2.any():
        print("  the centre's fall from its start [mm]: t [s], the run, Glowinski's speed integrated, the second reference")
        for t, y in zip(t2[late2], y2[late2]):
            print(f"  {t:.4f}  {1e3 * (r.y0 - np.interp(t, r.t, r.y)):7.3f}  "
                  f"{1e3 * (r.y0 - reference_height(t_ref, v_ref, r.y0, t)):7.3f}  {1e3 * (r.y0 - y):7.3f}")


def plot(groups, extrapolated, times, t_ref, v_ref, prefix):
    plt = _pyplot()
    if plt is None:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    markers = "osd^v<>"
    for k, (name, rows) in enumerate(groups.items()):
        dx = [r.dx0 for r in rows if r.reaches_peak]
        axes[0].plot(dx, [100 * r.peak_dev() for r in rows if r.reaches_peak], "-" + markers[k % 7], label=name)
        e = extrapolated[name]["peak"]
        if e is not None and e.usable:
            axes[0].plot([0], [100 * (e.value - REFERENCE_MAX_SPEED) / REFERENCE_MAX_SPEED], markers[k % 7],
                         mfc="none", ms=9, color=axes[0].lines[-1].get_color(),
                         label=f"{name}: extrapolated (p = {e.order:.2f})")
        for j, t in enumerate(times):
            ok = [r for r in rows if np.isfinite(r.speed[t])]
            axes[1].plot([r.dx0 for r in ok], [100 * r.dev(t) for r in ok], "-" + markers[k % 7],
                         color=f"C{j}", alpha=1.0 if k == 0 else 0.55, label=f"{name}, t = {t:g} s")
    axes[0].axhspan(-1, 1, color="k", alpha=0.1, label="within 1 %")
    axes[0].set_title("peak fall speed against Glowinski et al. (0.05575 m/s)")
    axes[1].axhspan(-3, 3, color="k", alpha=0.1)
    axes[1].set_title("fall speed at fixed times against the reference")
    for ax in axes:
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlim(left=-1e-5)
        ax.set_xlabel("dx0 [m]")
        ax.set_ylabel("(run - ref) / ref [%]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    save_figure(plt, fig, prefix + "falling_convergence.png")

    fig, ax = plt.subplots(figsize=(7, 4.2), layout="constrained")
    styles = {1.0: "-", 2.0: "--", 4.0: ":"}
    for name, rows in groups.items():
        for r in rows:
            ax.plot(r.t_cmp, 100 * r.dev_cmp, styles.get(r.c, "-."), marker=".",
                    label=f"{r.method}, c = {r.c:g}, dx0 = {r.dx0:.3g}")
    ax.axhspan(-3, 3, color="k", alpha=0.1)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_ylim(-15, 15)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("fall speed (run - ref) / ref [%]")
    ax.set_title("Falling cylinder: deviation from Glowinski et al. at the reference times")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    save_figure(plt, fig, prefix + "falling_deviation.png")


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--times", type=parse_times, default=[0.05, 0.1, 0.2, 0.3],
                        help="comma-separated times of the fixed-time comparison [s]")
    parser.add_argument("--from", dest="t_from", type=float, default=0.05,
                        help="the finest runs are compared at every reference time from this on [s]")
    parser.add_argument("--to", dest="t_to", type=float, default=float("inf"),
                        help="... and up to this [s] (default: every reference time)")
    parser.add_argument("--landing", type=float, default=None,
                        help="compare each run's landing from this time on, by time and by gap [s]")
    parser.add_argument("--peak-tol", type=parse_bound, default=0.01, help="bound on the extrapolated peak")
    parser.add_argument("--v-tol", type=parse_bound, default=0.03, help="bound on the finest run's fall speed")
    parser.add_argument("--png", default=None, help="prefix of the figures (default: the first run's folder)")
    args = parser.parse_args()

    t_ref, v_ref = load_reference_csv(os.path.join(HERE, "reference_glowinski2001_v.csv"))
    measured = [Measured(r, args.times, t_ref, v_ref) for r in load_runs(args.runs)]
    ref_at = measured[0].ref
    checker = Checker()

    by_resolution, by_sound_speed = study_groups(measured)
    extrapolated = {}
    for name, rows in by_resolution.items():
        extrapolated[name] = study(f"{name}: over dx0", rows, lambda r: r.dx0, args.times, ref_at)
        finest = min(rows, key=lambda r: r.dx0)
        later = (finest.t_cmp >= args.t_from) & (finest.t_cmp <= args.t_to)
        if later.any():
            worst = int(np.argmax(np.abs(finest.dev_cmp[later])))
            print(f"  finest ({finest.dx0:.3g} m) at the {later.sum()} reference times from {args.t_from:g} s"
                  f"{'' if np.isinf(args.t_to) else f' to {args.t_to:g} s'}: worst "
                  f"{finest.dev_cmp[later][worst]:+.2%} at t = {finest.t_cmp[later][worst]:.4f} s (run to "
                  f"{finest.t_end:.3f} s)")
        if args.check and len(rows) >= 3:
            e = extrapolated[name]["peak"]
            if args.peak_tol is not None:
                ok = e is not None and e.usable
                dev = (e.value - REFERENCE_MAX_SPEED) / REFERENCE_MAX_SPEED if ok else float("nan")
                checker.require(ok and abs(dev) <= args.peak_tol,
                                f"{name}: extrapolated peak " + (f"{e.value:.5f} m/s, {dev:+.2%} of "
                                f"{REFERENCE_MAX_SPEED} (bound {args.peak_tol:.0%})" if ok else "not available"))
            if args.v_tol is not None and later.any():
                over = np.abs(finest.dev_cmp[later]) > args.v_tol
                worst = int(np.argmax(np.abs(finest.dev_cmp[later])))
                checker.require(not over.any(), f"{name}, dx0 = {finest.dx0:.3g} m: fall speed within "
                                f"{args.v_tol:.0%} of the reference at {(~over).sum()} of the {later.sum()} reference "
                                f"times from {args.t_from:g} s{'' if np.isinf(args.t_to) else f' to {args.t_to:g} s'} (worst "
                                f"{finest.dev_cmp[later][worst]:+.2%} at "
                                f"t = {finest.t_cmp[later][worst]:.4f} s)")
                if finest.t_end < min(t_ref[-1], args.t_to):
                    checker.require(False, f"{name}: the finest run ends at {finest.t_end:.3f} s, before the "
                                    f"reference's last time {t_ref[-1]:.3f} s")

    for name, rows in by_sound_speed.items():
        study(f"{name}: over the sound speed (extrapolated in 1 / c)", rows, lambda r: 1.0 / r.c, args.times, ref_at)

    if args.landing is not None:
        for r in measured:
            landing(r, t_ref, v_ref, args.landing)

    if not args.no_figures:
        prefix = args.png if args.png is not None else os.path.join(measured[0].run.dir, "")
        plot(by_resolution, extrapolated, args.times, t_ref, v_ref, prefix)
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Check a many-body sedimentation run: no overlap at any record, and the pile at rest at the end.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--rest-tol T] [--no-figures]

For each run (an output folder of case.json: bodies of any shape in a box) the script rebuilds
every body's outline at every record from bodies.npy (x, y, theta) and the case's shapes (256
points per outline, so an outline is within 1e-4 of its size of the true curve), and prints:
  * the smallest gap between any two bodies and between any body and a wall over the run, in
    dx0 (a negative gap is an overlap), with the record and the bodies where it occurs (gaps
    between bodies are measured up to 4 dx0, twice the contact's range: a smallest gap above
    that is reported as 4 dx0);
  * the largest body speed over the run and the largest at the last record (|V| + |omega| times
    the body's circumradius), and the time after which no body moved faster than --rest-tol of
    the largest.
It writes sedimentation_speed.png (largest and mean body speed against time) and the last
snapshot.

--check: no overlap (smallest gaps > 0; the contact force starts at range_dx0 = 2 dx0, so a
correct run keeps a fraction of dx0), the run completed, and at the last record every body
slower than --rest-tol (default 0.01) of the largest speed any body reached.
Needs numpy; matplotlib for the figures.
"""
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import (Checker, analysis_parser, body_outline, load_runs, parse_bound, placed_outline,  # noqa: E402
                     plot_snapshots, save_figure, _pyplot)

def signed_gap(a, b, centre_a=None, reach_a=None, centre_b=None, reach_b=None, far=None):
    """Smallest distance between two convex outlines (counter-clockwise), negative when they overlap
    (then minus the deepest point of one inside the other). With the centres, the reaches (largest
    distance of an outline point from its centre) and `far`: a point of one outline farther than
    reach + far from the other's centre is neither inside the other nor closer to it than far, so
    only the others are tested (against every edge of the other outline); a pair with none left
    is at least far apart and gives far."""
    pa, pb = a, b
    if far is not None:
        pa = a[np.hypot(*(a - centre_b).T) < reach_b + far]
        pb = b[np.hypot(*(b - centre_a).T) < reach_a + far]
        if len(pa) == 0 and len(pb) == 0:
            return float(far)

    def inside_depth(p, poly):
        if len(p) == 0:
            return math.inf
        e = np.roll(poly, -1, axis=0) - poly
        n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]  # outward
        d = np.einsum("pek,ek->pe", p[:, None, :] - poly[None, :, :], n)
        return d.max(axis=1).min()   # < 0 inside: -depth

    depth = min(inside_depth(pa, b), inside_depth(pb, a))
    if depth < 0:
        return float(depth)

    def point_segment(p, poly):
        if len(p) == 0:
            return math.inf
        q = np.roll(poly, -1, axis=0)
        e = q - poly
        t = np.clip(np.einsum("pek,ek->pe", p[:, None, :] - poly[None, :, :], e) / np.einsum("ek,ek->e", e, e), 0, 1)
        closest = poly[None, :, :] + t[:, :, None] * e[None, :, :]
        return np.linalg.norm(p[:, None, :] - closest, axis=2).min()

    gap = float(min(point_segment(pa, b), point_segment(pb, a)))
    return gap if far is None else min(gap, float(far))


def outside_distance(points, polygon):
    """The largest distance of `points` from the convex `polygon` (counter-clockwise) when they lie
    outside it or on it: each point's distance to the nearest edge."""
    q = np.roll(polygon, -1, axis=0)
    e = q - polygon
    t = np.clip(np.einsum("pek,ek->pe", points[:, None, :] - polygon[None, :, :], e) / np.einsum("ek,ek->e", e, e), 0, 1)
    closest = polygon[None, :, :] + t[:, :, None] * e[None, :, :]
    return float(np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1).max())


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--rest-tol", type=parse_bound, default=0.01)
    args = parser.parse_args()
    checker = Checker()
    runs = load_runs(args.runs)
    curves = []
    for run in runs:
        rows = run.all_bodies
        shapes = [body_outline(b["shape"]) for b in run.case["bodies"]]
        n = len(shapes)
        reach = np.array([np.linalg.norm(s, axis=1).max() for s in shapes])
        # Every eighth point of a curved outline: a polygon inside it, within slack[k] of every
        # point of it; a pair's gap between these is at most slack[i] + slack[j] above the gap
        # between the full outlines, so only pairs whose coarse gap minus that can beat the
        # smallest gap so far are measured on the full outlines (the same figures, found sooner).
        coarse = [s[::8] if len(s) >= 64 else s for s in shapes]
        slack = np.array([max(outside_distance(s, c), 0.0) for s, c in zip(shapes, coarse)])
        # The rows of each record together, by body: one sort instead of a search per record.
        rows = rows[np.lexsort((rows["body"], rows["t"]))]
        times, first, counts = np.unique(rows["t"], return_index=True, return_counts=True)
        (x0, x1), (y0, y1) = run.extent("x"), run.extent("y")
        periodic_x = run.case["domain"]["periodic_x"]
        worst_pair = (math.inf, None, None, None)
        worst_wall = (math.inf, None, None)
        top, mean = [], []
        far = 4 * run.dx0  # gaps beyond it are reported as it (the contact acts below 2 dx0)
        for t, i0, count in zip(times, first, counts):
            r = rows[i0:i0 + count]
            if len(r) != n:
                raise SystemExit(f"error: {run.dir}: {len(r)} body rows at t = {t}, the case has {n} bodies")
            pts = [placed_outline(shapes[k], r["x"][k], r["y"][k], r["theta"][k]) for k in range(n)]
            cpts = [placed_outline(coarse[k], r["x"][k], r["y"][k], r["theta"][k]) for k in range(n)]
            for k in range(n):
                lo, hi = pts[k].min(axis=0), pts[k].max(axis=0)
                walls = [lo[1] - y0, y1 - hi[1]] + ([] if periodic_x else [lo[0] - x0, x1 - hi[0]])
                g = min(walls)
                if g < worst_wall[0]:
                    worst_wall = (g, t, k)
            cx, cy = r["x"], r["y"]
            for i in range(n):
                near = np.nonzero((np.hypot(cx[i + 1:] - cx[i], cy[i + 1:] - cy[i]) < reach[i] + reach[i + 1:] + 2 * run.dx0))[0]
                for j in near + i + 1:
                    centres = ((cx[i], cy[i]), reach[i], (cx[j], cy[j]), reach[j], far)
                    if signed_gap(cpts[i], cpts[j], *centres) - slack[i] - slack[j] >= worst_pair[0]:
                        continue
                    g = signed_gap(pts[i], pts[j], *centres)
                    if g < worst_pair[0]:
                        worst_pair = (g, t, i, int(j))
            speed = np.hypot(r["vx"], r["vy"]) + np.abs(r["omega"]) * reach
            top.append(speed.max())
            mean.append(speed.mean())
        top, mean = np.array(top), np.array(mean)
        peak = float(top.max())
        moving = np.nonzero(top > (args.rest_tol or 0.01) * peak)[0]
        rest_from = float(times[moving[-1] + 1]) if len(moving) and moving[-1] + 1 < len(times) else None
        print(f"{run.dir}: {run.label}, {n} bodies, {len(times)} records to t = {times[-1]:.3f} s ({run.meta['status']})")
        print(f"  smallest body-body gap {worst_pair[0] / run.dx0:.3f} dx0 (bodies {worst_pair[2]} and {worst_pair[3]}, "
              f"t = {worst_pair[1]:.3f} s); smallest body-wall gap {worst_wall[0] / run.dx0:.3f} dx0 "
              f"(body {worst_wall[2]}, t = {worst_wall[1]:.3f} s)")
        print(f"  largest body speed {peak:.4g} m/s; at the end {top[-1]:.3g} m/s ({top[-1] / peak:.2%} of it); "
              f"every body below {args.rest_tol or 0.01:.0%} of it from t = {rest_from} s")
        curves.append((run, times, top, mean))
        if args.check:
            checker.require(run.meta["status"] == "completed", f"{run.dir}: status {run.meta['status']}")
            checker.require(worst_pair[0] > 0, f"{run.dir}: smallest body-body gap {worst_pair[0] / run.dx0:.3f} dx0 (> 0)")
            checker.require(worst_wall[0] > 0, f"{run.dir}: smallest body-wall gap {worst_wall[0] / run.dx0:.3f} dx0 (> 0)")
            if args.rest_tol is not None:
                checker.require(top[-1] <= args.rest_tol * peak,
                                f"{run.dir}: fastest body at the end {top[-1]:.3g} m/s, {top[-1] / peak:.2%} of the "
                                f"largest speed (bound {args.rest_tol:.0%})")

    if not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
            for run, times, top, mean in curves:
                ax.semilogy(times, top, label=f"{run.label}: fastest body")
                ax.semilogy(times, mean, "--", label=f"{run.label}: mean")
            ax.set_xlabel("t [s]")
            ax.set_ylabel("|V| + |omega| r_max [m/s]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            save_figure(plt, fig, os.path.join(runs[0].dir, "sedimentation_speed.png"))
            plot_snapshots(runs, None, "speed", os.path.join(runs[0].dir, "sedimentation_snapshot.png"))
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Compare lid-driven cavity runs with Ghia, Ghia & Shin (1982): the steady centreline velocities.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--tol T] [--density-tol D] [--no-figures]

For each run (an output folder of case_re100.json or case_re1000.json, or any square cavity whose
lid is the top side of its box), the Reynolds number U L / nu picks the reference column (100 or
1000). From the last snapshot the script samples u on the vertical centreline x = L/2 and v on the
horizontal one y = L/2 at the reference points (a Shepard average of the particles within the
kernel support, walls included), prints them against the reference, and prints how steady the run
is (the change of the kinetic energy over its last fifth) and how far its mean density strayed
from rho0 (fluid.npy). It writes cavity_centrelines.png (u(y) and v(x) against the reference) and
cavity_snapshot_NNNNNN.png into the first run's folder.

--check exits with status 1 naming every violation:
  |u - u_ref| / U and |v - v_ref| / U at every interior reference point within --tol; the default
  is the bound for the run's Reynolds number, from the convergence study in docs/validation/example_cases.md
  (lid-driven cavity): the error at the resolution of the case file with a margin;
  max |mean rho / rho0 - 1| over the run within --density-tol (0.001).
Needs numpy; matplotlib for the figures.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import (Checker, analysis_parser, load_runs, parse_bound, plot_snapshots, save_figure,  # noqa: E402
                     sph_sample, _pyplot)

# Default bounds on max |velocity - Ghia| / U over the interior reference points, per Reynolds
# number, about twice the error measured at the case file's resolution (docs/validation/example_cases.md,
# lid-driven cavity): Re 100 at 100 x 100 0.0096 (50 x 50: 0.0142). Re 1000 at 100 x 100 (t U / L =
# 100) 0.0426, with no second resolution to compare (50 x 50 blows up at the lid's corner): the
# bound is 1.4 times that error.
DEFAULT_TOL = {100: 0.02, 1000: 0.06}


def load_ghia():
    rows = [line.strip().split(",") for line in open(os.path.join(HERE, "reference_ghia1982.csv"))
            if line.strip() and not line.startswith("#")][1:]
    table = {"u": [], "v": []}
    for which, position, re100, re1000 in rows:
        table[which].append((float(position), float(re100), float(re1000)))
    return {k: np.array(v) for k, v in table.items()}


def cavity_parameters(run):
    case = run.case
    lid = case["walls"][0]["velocity_m_s"]["top"][0]
    x0, x1 = run.extent("x")
    y0, y1 = run.extent("y")
    return lid, (x0, x1, y0, y1), lid * (x1 - x0) / run.nu, run.rho0


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--tol", type=parse_bound, default=None,
                        help="bound on |u - u_ref| / U and |v - v_ref| / U (default: per Reynolds number)")
    parser.add_argument("--density-tol", type=parse_bound, default=0.001,
                        help="bound on max |mean rho / rho0 - 1| ('off' to skip)")
    args = parser.parse_args()

    ghia = load_ghia()
    runs = load_runs(args.runs)
    checker = Checker()
    profiles = []
    for run in runs:
        U, (x0, x1, y0, y1), re, rho0 = cavity_parameters(run)
        L = x1 - x0
        column = 1 if abs(re - 100) < 1 else 2 if abs(re - 1000) < 10 else None
        index, t, particles = run.snapshot()
        print(f"{run.dir}: {run.label}, Re = {re:.4g}, status {run.meta['status']}, last snapshot at t = {t:.4g} s "
              f"(t U / L = {t * U / L:.3g})")
        fluid = run.fluid
        last = fluid["t"] >= 0.8 * fluid["t"][-1]
        ke = fluid["kinetic_energy"][last]
        drift = float(np.max(np.abs(fluid["mean_density"] / rho0 - 1)))
        print(f"  kinetic energy over the last fifth: {ke.min():.5g} to {ke.max():.5g} "
              f"({(ke.max() - ke.min()) / ke.max():.2%}); max |mean rho / rho0 - 1| = {drift:.2e}")
        dense = np.linspace(0, 1, 201)
        samples = {
            "u": sph_sample(particles, np.column_stack([np.full_like(dense, x0 + 0.5 * L), y0 + dense * L]),
                            run.dx0, ("vx",))["vx"] / U,
            "v": sph_sample(particles, np.column_stack([x0 + dense * L, np.full_like(dense, y0 + 0.5 * L)]),
                            run.dx0, ("vy",))["vy"] / U,
        }
        profiles.append((run, dense, samples, column))
        if column is None:
            print(f"  no reference for Re = {re:.4g} (the reference has Re = 100 and 1000)")
            continue
        worst = 0.0
        for which, field in (("u", "vx"), ("v", "vy")):
            ref = ghia[which]
            interior = (ref[:, 0] > 0) & (ref[:, 0] < 1)
            pos, val = ref[interior, 0], ref[interior, column]
            points = (np.column_stack([np.full_like(pos, x0 + 0.5 * L), y0 + pos * L]) if which == "u"
                      else np.column_stack([x0 + pos * L, np.full_like(pos, y0 + 0.5 * L)]))
            got = sph_sample(particles, points, run.dx0, (field,))[field] / U
            print(f"  {which} on the {'vertical' if which == 'u' else 'horizontal'} centreline: "
                  f"{'y' if which == 'u' else 'x'}/L   run      Ghia     (run - Ghia) / U")
            for p_, g, r in zip(pos, got, val):
                print(f"    {p_:.4f}   {g:+.4f}  {r:+.4f}  {g - r:+.4f}")
            worst_here = float(np.max(np.abs(got - val)))
            print(f"    max |run - Ghia| / U = {worst_here:.4f}")
            worst = max(worst, worst_here)
        tol = args.tol if args.tol is not None else DEFAULT_TOL[100 if column == 1 else 1000]
        if args.check:
            checker.require(worst <= tol, f"{run.dir}: max |velocity - Ghia| / U = {worst:.4f} (bound {tol:g})")
            if args.density_tol is not None:
                checker.require(drift <= args.density_tol,
                                f"{run.dir}: max |mean rho / rho0 - 1| = {drift:.2e} (bound {args.density_tol:g})")

    if not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, (au, av) = plt.subplots(1, 2, figsize=(11, 4.8), layout="constrained")
            for run, dense, samples, column in profiles:
                au.plot(samples["u"], dense, label=run.label)
                av.plot(dense, samples["v"], label=run.label)
            columns = {c for *_, c in profiles if c is not None}
            for c in sorted(columns):
                re_label = "100" if c == 1 else "1000"
                au.plot(ghia["u"][:, c], ghia["u"][:, 0], "ko", mfc="none", label=f"Ghia et al. 1982, Re = {re_label}")
                av.plot(ghia["v"][:, 0], ghia["v"][:, c], "ko", mfc="none", label=f"Ghia et al. 1982, Re = {re_label}")
            au.set_xlabel("u / U at x = L/2")
            au.set_ylabel("y / L")
            av.set_xlabel("x / L")
            av.set_ylabel("v / U at y = L/2")
            for a in (au, av):
                a.grid(alpha=0.3)
                a.legend(fontsize=8)
            fig.suptitle("Lid-driven cavity: centreline velocities")
            out = os.path.join(runs[0].dir, "cavity_centrelines.png")
            save_figure(plt, fig, out)
            index = runs[0].snapshot()[0]
            shot = plot_snapshots(runs, None, "speed", os.path.join(runs[0].dir, f"cavity_snapshot_{index:06d}.png"))
            if shot:
                print(f"wrote {shot}")
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

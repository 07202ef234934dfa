#!/usr/bin/env python3
"""Compare a plane Poiseuille start-up with its series solution (Morris, Fox & Zhu 1997, eq. 22).

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--tol T] [--no-figures]

For each run (an output folder of case.json: a channel periodic in x between walls at the domain's
y ends, driven by fluid.body_force_m_s2) and each of its snapshots, the script compares the fluid
particles' u with the series solution at their own height and time,

    u(y, t) = F L^2 / nu [ eta (1 - eta) / 2 - sum_{n odd} 4 / (pi^3 n^3) sin(n pi eta) e^(-n^2 pi^2 nu t / L^2) ],

eta = y / L, and prints the largest |u - u_exact| / u_max per snapshot (u_max = F L^2 / (8 nu)). It
writes poiseuille_profiles.png (the profiles at the snapshot times against the solution).

--check: the largest deviation over all snapshots within --tol (default 0.0015). The case file
(25 spacings across) measures 6.8e-4 and 1.7e-4 at 50 spacings (docs/validation/example_cases.md, Poiseuille):
second order in dx0, so the error is the discretisation's, and the bound is about twice it.
Needs numpy; matplotlib for the figure.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, load_runs, parse_bound, save_figure, _pyplot  # noqa: E402


def series_velocity(eta, t, gap, nu, force):
    """Morris, Fox & Zhu (1997), eq. 22; the sum stops once its terms are below 1e-17."""
    a = np.pi ** 2 * nu * t / gap ** 2
    total = np.zeros_like(eta)
    n = 1
    while True:
        amplitude = 4.0 / (np.pi ** 3 * n ** 3) * np.exp(-n * n * a)
        total += amplitude * np.sin(n * np.pi * eta)
        if amplitude < 1e-17 or n > 200001:
            break
        n += 2
    return force * gap ** 2 / nu * (0.5 * eta * (1 - eta) - total)


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--tol", type=parse_bound, default=0.0015, help="bound on max |u - u_exact| / u_max")
    args = parser.parse_args()

    checker = Checker()
    runs = load_runs(args.runs)
    shown = []
    for run in runs:
        fluid = run.case["fluid"]
        nu = run.nu
        force = fluid["body_force_m_s2"][0]
        y0, y1 = run.extent("y")
        gap = y1 - y0
        u_max = force * gap ** 2 / (8 * nu)
        table = np.load(os.path.join(run.dir, "snapshots.npy"))
        print(f"{run.dir}: {run.label}, gap {gap:.4g} m, u_max = {u_max:.4g} m/s, {len(table)} snapshots")
        worst = 0.0
        for row in table:
            _, t, p = run.snapshot(int(row["index"]))
            f = p[p["kind"] == 0]
            eta = (f["y"] - y0) / gap
            exact = series_velocity(eta, t, gap, nu, force)
            dev = float(np.max(np.abs(f["vx"] - exact))) / u_max
            worst = max(worst, dev)
            print(f"  t = {t:7.4f} s: centre u = {np.interp(0.5, *zip(*sorted(zip(eta, f['vx'])))) / u_max:.5f} u_max "
                  f"(exact {series_velocity(np.array([0.5]), t, gap, nu, force)[0] / u_max:.5f}), "
                  f"max |u - u_exact| / u_max = {dev:.2e}")
            shown.append((run, t, eta, f["vx"] / u_max))
        print(f"  largest deviation: {worst:.2e} of u_max")
        if args.check and args.tol is not None:
            checker.require(worst <= args.tol, f"{run.dir}: max |u - u_exact| / u_max = {worst:.2e} (bound {args.tol:g})")

    if not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, ax = plt.subplots(figsize=(6.5, 4.8), layout="constrained")
            run0 = runs[0]
            fluid = run0.case["fluid"]
            nu = run0.nu
            y0, y1 = run0.extent("y")
            gap, force = y1 - y0, fluid["body_force_m_s2"][0]
            eta_line = np.linspace(0, 1, 201)
            for k, (run, t, eta, u) in enumerate(s for s in shown if s[0] is run0):
                exact = series_velocity(eta_line, t, gap, nu, force) / (force * gap ** 2 / (8 * nu))
                ax.plot(exact, eta_line, "k-", lw=0.8, label="Morris et al. 1997, eq. 22" if k == 0 else None)
                ax.plot(u, eta, ".", ms=3, label=f"t = {t:.2g} s")
            ax.set_xlabel("u / u_max")
            ax.set_ylabel("y / L")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=2)
            ax.set_title("Plane Poiseuille start-up")
            out = os.path.join(run0.dir, "poiseuille_profiles.png")
            save_figure(plt, fig, out)
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

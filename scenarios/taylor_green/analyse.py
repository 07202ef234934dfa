#!/usr/bin/env python3
"""Compare a Taylor-Green vortex run with the exact viscous decay.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--rate-tol T] [--field-tol F] [--no-figures]

The vortex u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky) (k = 2 pi / L) decays as e^(-2 nu k^2 t),
its kinetic energy as e^(-4 nu k^2 t) (Taylor & Green 1937). For each run the script fits the decay
rate of the kinetic energy (fluid.npy, least squares on log KE over the first e-folding time, as
tests/test_fluid_flows.cpp does) and compares it with 4 nu k^2; at every snapshot it compares the
velocity field with the exact one, max |V - V_exact| / (U e^(-2 nu k^2 t)). It writes
taylor_green_energy.png.

--check: the fitted rate within --rate-tol (relative, default 0.02) of 4 nu k^2, and the field
error within --field-tol (default 0.03) at every snapshot. The case file (50 x 50) measures a rate
error of 1.08 % and a field error of 0.0154, 0.61 % and 0.0049 at 100 x 100 (docs/validation/example_cases.md,
Taylor-Green): the bounds are about twice the case file's figures.
Needs numpy; matplotlib for the figure.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, load_runs, parse_bound, save_figure, _pyplot  # noqa: E402


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--rate-tol", type=parse_bound, default=0.02)
    parser.add_argument("--field-tol", type=parse_bound, default=0.03)
    args = parser.parse_args()

    checker = Checker()
    runs = load_runs(args.runs)
    curves = []
    for run in runs:
        fluid = run.case["fluid"]
        nu = run.nu
        U = run.case["initial_velocity"]["amplitude_m_s"]
        L = run.length("x")
        k = 2 * np.pi / L
        exact_rate = 4 * nu * k * k
        f = run.fluid
        t, ke = f["t"], f["kinetic_energy"]
        t_e = 1 / exact_rate
        fit = t <= t_e
        rate = -np.polyfit(t[fit], np.log(ke[fit]), 1)[0]
        rate_error = abs(rate - exact_rate) / exact_rate
        print(f"{run.dir}: {run.label}, Re = {U * L / nu:.4g}: kinetic-energy decay rate {rate:.5f} 1/s over "
              f"t <= {t_e:.3g} s (exact 4 nu k^2 = {exact_rate:.5f}, error {rate_error:.2%}); "
              f"max |mean rho / rho0 - 1| = {np.max(np.abs(f['mean_density'] / fluid['density_kg_m3'] - 1)):.1e}")
        worst_field = 0.0
        table = np.load(os.path.join(run.dir, "snapshots.npy"))
        for row in table:
            _, ts, p = run.snapshot(int(row["index"]))
            q = p[p["kind"] == 0]
            decay = np.exp(-2 * nu * k * k * ts)
            ue = U * np.sin(k * q["x"]) * np.cos(k * q["y"]) * decay
            ve = -U * np.cos(k * q["x"]) * np.sin(k * q["y"]) * decay
            err = float(np.max(np.hypot(q["vx"] - ue, q["vy"] - ve))) / (U * decay)
            worst_field = max(worst_field, err)
            print(f"  t = {ts:.3f} s: max |V - V_exact| / (U e^(-2 nu k^2 t)) = {err:.4f}")
        curves.append((run, t, ke / ke[0], exact_rate))
        if args.check:
            if args.rate_tol is not None:
                checker.require(rate_error <= args.rate_tol,
                                f"{run.dir}: decay rate error {rate_error:.2%} (bound {args.rate_tol:.0%})")
            if args.field_tol is not None:
                checker.require(worst_field <= args.field_tol,
                                f"{run.dir}: velocity field error {worst_field:.4f} (bound {args.field_tol:g})")

    if not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, ax = plt.subplots(figsize=(6.5, 4.5), layout="constrained")
            for run, t, ratio, rate in curves:
                ax.semilogy(t, ratio, label=run.label)
            run, t, _, rate = curves[0]
            ax.semilogy(t, np.exp(-rate * t), "k--", label="exact, e^(-4 nu k^2 t)")
            ax.set_xlabel("t [s]")
            ax.set_ylabel("KE / KE(0)")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=8)
            ax.set_title("Taylor-Green vortex: kinetic energy")
            out = os.path.join(runs[0].dir, "taylor_green_energy.png")
            save_figure(plt, fig, out)
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

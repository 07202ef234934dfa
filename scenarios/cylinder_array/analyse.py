#!/usr/bin/env python3
"""The drag on a cylinder held fixed in a periodic flow (one cell of a square array).

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--balance-tol T] [--no-figures]

For each run (an output folder of case.json: a domain periodic in x and y, one fixed body, the
fluid driven by fluid.body_force_m_s2) the script prints the drag F_x on the body (bodies.npy,
eqs. 16-17 for the direct method, eqs. 18-19 for the immersed boundary), its approach to the
steady state, and two checks of it:
  * the momentum balance: in a steady periodic flow the body carries the body force on all the
    fluid particles, F = rho0 g A (exact): A = L^2 - A_body with the direct method, A = L^2 with
    the immersed boundary, whose fluid fills the body and is held against g by the forcing;
  * the dimensionless drag k = F_SA / (mu U), U the mean velocity over the cell (the fluid
    momentum of fluid.npy over rho0 L^2, solid counted as still), against Sangani & Acrivos (1982)
    for slow flow through a square array: their series k = 4 pi / (-ln(phi)/2 - 0.738 + phi -
    0.887 phi^2 + 2.038 phi^3), which gives their Table 1 (15.56 at phi = 0.05, 24.83 at 0.1) to
    0.1 %. Their F_SA is the force per cylinder of the flow driven by a mean pressure gradient,
    F_SA = G L^2; the body force drives the same velocity field with G = rho0 g, so F_SA is the
    direct method's F plus rho0 g A_body, and the immersed boundary's F as it stands.
It writes cylinder_array_drag.png (F / (rho0 g A) against time).

--check: |F / (rho0 g A) - 1| over the last tenth of the run within --balance-tol (default 0.02:
the run ends where the flow rate is within e^-6 of steady, see case.json; measured 0.981 direct,
1.002 ib), and k within --drag-tol (default 0.05) of Sangani & Acrivos: measured
(docs/validation/example_cases.md §6.4) -1.2 % with the direct method at R / dx0 = 8, the case file's
resolution, and -0.3 % with the immersed boundary's markers on the surface (-4.0 % and -6.9 %
with them retracted by 0.375 and 0.75 dx0); Re = 0.16 is not quite Stokes flow.
Needs numpy; matplotlib for the figure.
"""
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, load_runs, parse_bound, save_figure, _pyplot  # noqa: E402

# Sangani & Acrivos (1982), Table 1: square array, solid fraction phi -> F / (mu U).
SANGANI_ACRIVOS = [(0.05, 15.56), (0.10, 24.83), (0.20, 51.53), (0.30, 102.90), (0.40, 217.89)]


def sangani_acrivos_series(phi):
    return 4 * math.pi / (-0.5 * math.log(phi) - 0.738 + phi - 0.887 * phi ** 2 + 2.038 * phi ** 3)


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--balance-tol", type=parse_bound, default=0.02)
    parser.add_argument("--drag-tol", type=parse_bound, default=0.05)
    args = parser.parse_args()

    checker = Checker()
    runs = load_runs(args.runs)
    curves = []
    for run in runs:
        fluid = run.case["fluid"]
        rho0, nu = run.rho0, run.nu
        mu = nu * rho0
        g = fluid["body_force_m_s2"][0]
        L = run.length("x")
        area_cell = L * run.length("y")
        radius = run.radius(0)
        area_body = math.pi * radius ** 2
        phi = area_body / area_cell
        # What the body carries in the steady state: the body force on the fluid particles. With
        # the direct method those fill the cell outside the body; with the immersed boundary the
        # fluid fills the body too, and the forcing holds that fluid against g as well.
        fluid_fills_body = run.method != "direct"
        carried_area = area_cell if fluid_fills_body else area_cell - area_body
        expected = rho0 * g * carried_area
        b = run.bodies
        f = run.fluid
        late = b["t"] >= 0.9 * b["t"][-1]
        drag = float(np.mean(b["fx"][late]))
        balance = drag / expected
        late_f = f["t"] >= 0.9 * f["t"][-1]
        U = float(np.mean(f["momentum_x"][late_f])) / (rho0 * area_cell)
        # Sangani & Acrivos's F is the force per cylinder of the flow driven by a mean pressure
        # gradient G (F = G L^2 in the steady state): the disturbance's force plus the linear
        # pressure's push G A_body on the solid. A body force g on the fluid drives the same
        # velocity field with G = rho0 g; the direct method's force is the disturbance's alone,
        # the immersed boundary's already holds rho0 g A_body (the fluid inside the body).
        force_sa = drag + rho0 * g * (area_cell - carried_area)
        k = force_sa / (mu * U)
        print(f"{run.dir}: {run.label}, phi = {phi:.4f}, Re = U 2a / nu = {U * 2 * radius / nu:.3g}")
        print(f"  drag over the last tenth {drag:.5g} N/m against rho0 g A = {expected:.5g} N/m "
              f"(A = {'L^2' if fluid_fills_body else 'L^2 - A_body'}): "
              f"ratio {balance:.4f} (lift {float(np.mean(b['fy'][late])):+.2e} N/m)")
        print(f"  mean velocity over the cell U = {U:.5g} m/s; F / (mu U) = {k:.4g}; Sangani & Acrivos 1982 at "
              f"phi = {phi:.4f}: {sangani_acrivos_series(phi):.4g} (series; Table 1 has "
              + ", ".join(f"{p:g}: {v:g}" for p, v in SANGANI_ACRIVOS[:2]) + ")")
        curves.append((run, b["t"], b["fx"] / expected))
        if args.check and args.balance_tol is not None:
            checker.require(abs(balance - 1) <= args.balance_tol,
                            f"{run.dir}: drag / (rho0 g A) = {balance:.4f} (bound 1 +- {args.balance_tol:g})")
        if args.check and args.drag_tol is not None:
            reference = sangani_acrivos_series(phi)
            checker.require(abs(k / reference - 1) <= args.drag_tol,
                            f"{run.dir}: F / (mu U) = {k:.4g} against Sangani & Acrivos {reference:.4g} "
                            f"({k / reference - 1:+.1%}, bound {args.drag_tol:.0%})")

    if not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, ax = plt.subplots(figsize=(6.5, 4.5), layout="constrained")
            for run, t, ratio in curves:
                ax.plot(t, ratio, label=run.label)
            ax.axhline(1.0, color="k", lw=0.8, ls="--", label="steady balance, F = rho0 g A")
            ax.set_xlabel("t [s]")
            ax.set_ylabel("F_x / (rho0 g A)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            ax.set_title("Fixed cylinder in a periodic flow: drag")
            out = os.path.join(runs[0].dir, "cylinder_array_drag.png")
            save_figure(plt, fig, out)
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

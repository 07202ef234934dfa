#!/usr/bin/env python3
"""Schafer & Turek (1996) benchmark 2D-1: drag, lift and pressure drop of a cylinder in a channel, Re = 20.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--average S] [--no-figures]

For each run of case.json: c_D = 2 F_x / (rho U^2 D) and c_L = 2 F_y / (rho U^2 D) from bodies.npy
(F per unit depth, U = 2/3 of the inflow's centre-line speed, D the cylinder's diameter), averaged
over the last S seconds (default 15: the steady state after the ramp and its settling), with the
spread of the means of its 5 s thirds (how well the window averages out the channel's transverse
sound, 2 H / c = 0.27 s, which the particles' disorder keeps ringing); and dp = p(x_c - D/2, y_c) -
p(x_c + D/2, y_c), the pressures in front of and behind the cylinder, Shepard-averaged over the
fluid particles outside the cylinder and the body particles of each snapshot in the window and averaged over those snapshots. Reference:
scenarios/schafer_turek_2d1/reference_schafer_turek_1996.csv (Schafer & Turek 1996, the interval of the
published results, and the FeatFlow fine-grid values).

--check (the open-boundary issue's bounds): c_D within 2 % of 5.58, c_L within 0.003 of 0.0106, dp
within 3 % of 0.1175 Pa. Writes schafer_turek_2d1.png (c_D and c_L against time). Needs numpy;
matplotlib for the figure.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, force_coefficients, load_runs, plot_force_coefficients, sph_sample  # noqa: E402

REFERENCE = {"cD": 5.58, "cL": 0.0106, "dp": 0.1175}  # Schafer & Turek 1996 (FeatFlow: 5.5795, 0.010619, 0.11752)


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--average", type=float, default=15.0, help="average over the last S seconds")
    args = parser.parse_args()
    checker = Checker()
    runs = load_runs(args.runs)
    curves = []
    for run in runs:
        t, cd, cl, speed, diameter = force_coefficients(run)
        t0 = t[-1] - args.average
        w = t >= t0
        cd_mean, cl_mean = float(cd[w].mean()), float(cl[w].mean())
        thirds = [(t >= t0 + k * args.average / 3) & (t <= t0 + (k + 1) * args.average / 3) for k in range(3)]
        cd_thirds = [float(cd[m].mean()) for m in thirds]
        cl_thirds = [float(cl[m].mean()) for m in thirds]
        body = run.case["bodies"][0]["position_m"]
        probes = np.array([[body[0] - diameter / 2, body[1]], [body[0] + diameter / 2, body[1]]])
        table = np.load(os.path.join(run.dir, "snapshots.npy"))
        in_window = [k for k in range(len(table)) if table[k]["t"] >= t0]
        samples = []
        for k in in_window:
            _, ts, particles = run.snapshot(k)
            # The fluid side of the surface: with the immersed boundary, fluid particles fill the
            # cylinder too, and their pressure there is not the flow's.
            outside = np.hypot(particles["x"] - body[0], particles["y"] - body[1]) >= diameter / 2
            particles = particles[outside | (particles["kind"] != 0)]
            samples.append(sph_sample(particles, probes, run.dx0, fields=("p",), kinds=(0, 2))["p"])
        p = np.mean(samples, axis=0)
        dps = [float(q[0] - q[1]) for q in samples]
        dp = float(p[0] - p[1])
        print(f"{run.dir}: {run.label}, U = {speed:.4g} m/s, D = {diameter:.4g} m, Re = {speed * diameter / run.nu:.4g}, "
              f"t to {t[-1]:.4g} s")
        print(f"  c_D = {cd_mean:.4f} over t = {t0:.4g}-{t[-1]:.4g} s (thirds {', '.join(f'{v:.4f}' for v in cd_thirds)}; "
              f"range {cd[w].min():.4f} .. {cd[w].max():.4f}), reference {REFERENCE['cD']}: "
              f"{100 * (cd_mean / REFERENCE['cD'] - 1):+.2f} %")
        print(f"  c_L = {cl_mean:.5f} (thirds {', '.join(f'{v:.5f}' for v in cl_thirds)}; range {cl[w].min():.5f} .. "
              f"{cl[w].max():.5f}), reference {REFERENCE['cL']}")
        print(f"  dp = p(front) - p(back) = {p[0]:.5f} - {p[1]:.5f} = {dp:.5f} Pa over {len(samples)} snapshots "
              f"(each {min(dps):.5f} .. {max(dps):.5f}), reference {REFERENCE['dp']}: "
              f"{100 * (dp / REFERENCE['dp'] - 1):+.2f} %")
        curves.append((run.label, t, cd, cl))
        if args.check:
            checker.require(abs(cd_mean / REFERENCE["cD"] - 1) <= 0.02,
                            f"{run.dir}: c_D = {cd_mean:.4f}, {100 * (cd_mean / REFERENCE['cD'] - 1):+.2f} % from 5.58 (bound 2 %)")
            checker.require(abs(cl_mean - REFERENCE["cL"]) <= 0.003,
                            f"{run.dir}: c_L = {cl_mean:.5f}, {cl_mean - REFERENCE['cL']:+.5f} from 0.0106 (bound 0.003)")
            checker.require(abs(dp / REFERENCE["dp"] - 1) <= 0.03,
                            f"{run.dir}: dp = {dp:.5f} Pa, {100 * (dp / REFERENCE['dp'] - 1):+.2f} % from 0.1175 (bound 3 %)")
    if not args.no_figures and curves:
        plot_force_coefficients(curves, {"cD": (5.57, 5.59, "Schafer & Turek 1996"), "cL": (0.0104, 0.0110)},
                                {"cD": (0, 2 * REFERENCE["cD"]), "cL": (-0.1, 0.1)}, "Schafer-Turek 2D-1, Re = 20",
                                os.path.join(runs[0].dir, "schafer_turek_2d1.png"))
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Schafer & Turek (1996) benchmark 2D-2: the vortex street behind a cylinder in a channel, Re = 100.

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--window S] [--no-figures]

For each run of case.json, over the last S seconds (default 3): c_D = 2 F_x / (rho U^2 D) and
c_L = 2 F_y / (rho U^2 D) from bodies.npy (U = 2/3 of the inflow's centre-line speed, D the
diameter), low-passed at half the channel's lowest transverse acoustic frequency, c / (4 H) (the
weakly compressible fluid's sound rings between the walls at c / (2 H) = 18 Hz and its odd
multiples, with lift amplitudes of 0.2 at D = 10 dx0; the incompressible flow of the reference has
no such modes; the street's lift at 3 Hz and drag at 6 Hz pass); their largest values; the lift's
frequency f from the times of its upward zero crossings (interpolated linearly between records;
f = crossings - 1 over the time they span), and St = D f / U. The unfiltered maxima are printed
beside. Reference: scenarios/schafer_turek_2d1/reference_schafer_turek_1996.csv (Schafer & Turek 1996:
the interval of the published results).

--check (the open-boundary issue's bounds): St within 3 % of 0.300, c_D,max within 3 % of 3.23,
c_L,max within 5 % of 1.00, and at least five lift periods in the window. Writes
schafer_turek_2d2.png (c_D and c_L against time). Needs numpy; matplotlib for the figure.
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, analysis_parser, force_coefficients, load_runs, plot_force_coefficients  # noqa: E402

REFERENCE = {"St": 0.300, "cD_max": 3.23, "cL_max": 1.00}  # Schafer & Turek 1996, the middle of each interval


def lowpass(t, y, f_cut):
    """y resampled on a uniform grid over t, its spectrum above f_cut removed (a cosine taper from
    0.8 f_cut), back on t. Mirrored before the transform, so that the ends do not wrap into each other."""
    grid = np.linspace(t[0], t[-1], len(t))
    u = np.interp(grid, t, y)
    mirrored = np.concatenate([u, u[::-1]])
    f = np.fft.rfftfreq(len(mirrored), grid[1] - grid[0])
    gain = np.clip((f_cut - f) / (0.2 * f_cut), 0, 1)
    gain = 0.5 - 0.5 * np.cos(np.pi * gain)
    filtered = np.fft.irfft(np.fft.rfft(mirrored) * gain, len(mirrored))[: len(u)]
    return np.interp(t, grid, filtered)


def upward_crossings(t, y):
    """Times where y crosses zero upwards, linear between samples."""
    i = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--window", type=float, default=3.0, help="measure over the last S seconds")
    args = parser.parse_args()
    checker = Checker()
    curves = []
    runs = load_runs(args.runs)
    for run in runs:
        t, cd_raw, cl_raw, speed, diameter = force_coefficients(run)
        height = run.length("y")
        sound = float(run.case["fluid"]["sound_speed_m_s"])
        f_cut = sound / (4 * height)
        after = t >= 0.5 * t[-1]  # filtered from the street's onset on, so the ramp's rise does not ring into it
        cd, cl = cd_raw.copy(), cl_raw.copy()
        cd[after] = lowpass(t[after], cd_raw[after], f_cut)
        cl[after] = lowpass(t[after], cl_raw[after], f_cut)
        w = t >= t[-1] - args.window
        crossings = upward_crossings(t[w], cl[w] - cl[w].mean())
        periods = len(crossings) - 1
        f = periods / (crossings[-1] - crossings[0]) if periods >= 1 else float("nan")
        st = diameter * f / speed
        cd_max, cl_max = float(cd[w].max()), float(cl[w].max())
        print(f"{run.dir}: {run.label}, U = {speed:.4g} m/s, D = {diameter:.4g} m, Re = {speed * diameter / run.nu:.4g}, "
              f"window t = {t[w][0]:.4g} to {t[-1]:.4g} s")
        print(f"  lift: {periods} periods, f = {f:.4f} Hz, St = {st:.4f} (reference {REFERENCE['St']}: "
              f"{100 * (st / REFERENCE['St'] - 1):+.2f} %)")
        print(f"  low-passed at c / (4 H) = {f_cut:.3g} Hz (unfiltered: c_D,max {cd_raw[w].max():.4f}, "
              f"c_L,max {cl_raw[w].max():.4f})")
        print(f"  c_D,max = {cd_max:.4f} (reference {REFERENCE['cD_max']}: {100 * (cd_max / REFERENCE['cD_max'] - 1):+.2f} %), "
              f"c_D mean {cd[w].mean():.4f}")
        print(f"  c_L,max = {cl_max:.4f} (reference {REFERENCE['cL_max']}: {100 * (cl_max / REFERENCE['cL_max'] - 1):+.2f} %), "
              f"c_L min {cl[w].min():.4f}")
        curves.append((run.label, t, cd, cl))
        if args.check:
            checker.require(periods >= 5, f"{run.dir}: {periods} lift periods in the window (at least 5)")
            checker.require(abs(st / REFERENCE["St"] - 1) <= 0.03,
                            f"{run.dir}: St = {st:.4f}, {100 * (st / REFERENCE['St'] - 1):+.2f} % from 0.300 (bound 3 %)")
            checker.require(abs(cd_max / REFERENCE["cD_max"] - 1) <= 0.03,
                            f"{run.dir}: c_D,max = {cd_max:.4f}, {100 * (cd_max / REFERENCE['cD_max'] - 1):+.2f} % "
                            f"from 3.23 (bound 3 %)")
            checker.require(abs(cl_max / REFERENCE["cL_max"] - 1) <= 0.05,
                            f"{run.dir}: c_L,max = {cl_max:.4f}, {100 * (cl_max / REFERENCE['cL_max'] - 1):+.2f} % "
                            f"from 1.00 (bound 5 %)")
    if not args.no_figures and curves:
        plot_force_coefficients(curves, {"cD": (3.22, 3.24, "c_D,max, Schafer & Turek 1996"), "cL": (0.99, 1.01)},
                                {"cD": (0, 4), "cL": (-1.5, 1.5)}, "Schafer-Turek 2D-2, Re = 100",
                                os.path.join(runs[0].dir, "schafer_turek_2d2.png"))
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

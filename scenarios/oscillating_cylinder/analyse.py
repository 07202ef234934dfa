#!/usr/bin/env python3
"""Fit Morison's equation to the in-line force on a cylinder oscillating in fluid at rest, and compare
its drag and added-mass coefficients with Dutsch, Durst, Becker & Lienhart (1998).

Usage: analyse.py RUN_DIR [RUN_DIR ...] [--check] [--skip-periods N] [--cd-tol T] [--ci-tol T]
                  [--no-figures]

Each run is an output folder of case.json (or a variant of it): bodies[0] a circle of diameter D
with the prescribed motion V(t) = U sin(2 pi f t) along x, in fluid at rest. With theta = 2 pi f t,
Re = U D / nu and KC = U / (f D), the in-line force per unit depth (bodies.npy fx) is fitted by

    F(t) = - Ci rho0 (pi D^2 / 4) dV/dt - Cd rho0 D |V| V / 2            (Morison et al. 1950)

over whole periods after the first --skip-periods (default 2, the start from rest), in two ways:
  * least squares in the two coefficients (Dutsch et al.'s fit of their computed force);
  * Fourier averages over the same periods (Keulegan & Carpenter 1958):
        Cd = -3 / (4 rho0 D U^2) int F sin(theta) dtheta,
        Ci = -1 / (pi rho0 (pi D^2 / 4) U 2 pi f) int F cos(theta) dtheta.
The two agree exactly when F has Morison's form; their difference measures how far it does not, i.e.
how precisely any Morison coefficient describes this force. The script also prints the
coefficients of every period (the approach to the periodic state), the fit's rms residual, and the
rms transverse force against the rms in-line one (the flow at KC = 5, Re = 100 stays symmetric,
Dutsch et al.).

Reference (reference_dutsch1998.csv): Dutsch et al.'s coefficients at Re = 100, KC = 5, Cd = 2.09
and Ci = 1.45. --check: Cd within --cd-tol and Ci within --ci-tol (relative, default 0.05 each:
docs/validation/oscillating_cylinder.md says what sets them) by both fits, since the source's
pair stands for its force history rather than for one fitting procedure; and at least two fitted
periods. It writes oscillating_force.png (F / (rho0 U^2 D / 2) against t f over the fitted
periods, with the two Morison curves).
Needs numpy; matplotlib for the figure.
"""
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
from results import Checker, _pyplot, analysis_parser, load_runs, parse_bound, save_figure  # noqa: E402


def load_reference(path):
    """{'Re': .., 'KC': .., 'Cd': .., 'Ci': ..} from the one data row of the reference file."""
    with open(path) as f:
        rows = [line.strip() for line in f if line.strip() and not line.startswith("#")]
    keys = [k.strip() for k in rows[0].split(",")]
    values = [float(v) for v in rows[1].split(",")]
    return dict(zip(keys, values))


def oscillation(run):
    """(U, f, D) of bodies[0]: a circle with a sinusoidal motion along x, no mean, no phase."""
    body = run.case["bodies"][0]
    motion = body["motion"]
    if not isinstance(motion, dict) or motion.get("type") != "sinusoidal":
        raise SystemExit(f"error: {run.dir}: bodies[0].motion is not sinusoidal")
    amplitude = motion["velocity_amplitude_m_s"]
    if amplitude[1] != 0 or any(motion.get(k, 0) for k in ("phase_rad", "angular_amplitude_rad_s",
                                                             "mean_angular_velocity_rad_s")) \
            or any(motion.get("mean_velocity_m_s", [0, 0])):
        raise SystemExit(f"error: {run.dir}: the analysis needs V = U sin(2 pi f t) along x only")
    diameter = 2 * run.radius()
    if diameter is None:
        raise SystemExit(f"error: {run.dir}: bodies[0] is not a circle")
    return amplitude[0], motion["frequency_Hz"], diameter


class MorisonFit:
    """Least-squares and Fourier-averaged Morison coefficients of F(t) over [t0, t1] (whole periods)."""

    def __init__(self, t, force, u, f, diameter, rho0, t0, t1):
        keep = (t >= t0) & (t <= t1)
        self.t, self.force = t[keep], force[keep]
        omega = 2 * math.pi * f
        theta = omega * self.t
        v = u * np.sin(theta)
        dvdt = u * omega * np.cos(theta)
        area = math.pi * diameter ** 2 / 4
        # least squares: F = -Ci rho0 area dV/dt - Cd rho0 D |V| V / 2
        basis = np.column_stack([-rho0 * area * dvdt, -0.5 * rho0 * diameter * np.abs(v) * v])
        (self.ci_ls, self.cd_ls), *_ = np.linalg.lstsq(basis, self.force, rcond=None)
        self.residual_rms = float(np.sqrt(np.mean((self.force - basis @ [self.ci_ls, self.cd_ls]) ** 2)))
        self.force_max = float(np.max(np.abs(self.force)))
        # Fourier averages (trapezoid in theta over the whole periods)
        periods = (t1 - t0) * f
        self.cd_fourier = -3.0 / (4 * rho0 * diameter * u * u) * np.trapz(self.force * np.sin(theta), theta) / periods
        self.ci_fourier = -np.trapz(self.force * np.cos(theta), theta) / (math.pi * rho0 * area * u * omega) / periods
        self.basis = basis


def main():
    parser = analysis_parser(__doc__)
    parser.add_argument("--skip-periods", type=int, default=2,
                        help="periods left out at the start (the start from rest)")
    parser.add_argument("--cd-tol", type=parse_bound, default=0.05)
    parser.add_argument("--ci-tol", type=parse_bound, default=0.05)
    args = parser.parse_args()
    if args.skip_periods < 0:
        raise SystemExit(f"error: --skip-periods {args.skip_periods}: must be >= 0")
    ref = load_reference(os.path.join(HERE, "reference_dutsch1998.csv"))
    checker = Checker()
    curves = []
    for run in load_runs(args.runs):
        u, f, diameter = oscillation(run)
        re = u * diameter / run.nu
        kc = u / (f * diameter)
        t, fx, fy = run.t, run.bodies["fx"], run.bodies["fy"]
        n_whole = int(math.floor(t[-1] * f + 1e-9))
        fitted = n_whole - args.skip_periods
        print(f"{run.dir}: {run.label}, D / dx0 = {diameter / run.dx0:.3g}, Re = {re:.4g}, KC = {kc:.4g}, "
              f"beta = Re / KC = {re / kc:.4g}, c / U = {run.case['fluid']['sound_speed_m_s'] / u:.3g}, "
              f"to t f = {t[-1] * f:.3f} ({run.meta['status']})")
        if abs(re / ref["Re"] - 1) > 1e-6 or abs(kc / ref["KC"] - 1) > 1e-6:
            print(f"  note: the reference is at Re = {ref['Re']:g}, KC = {ref['KC']:g}")
        if fitted < 1:
            print(f"  fewer than {args.skip_periods + 1} whole periods: nothing to fit")
            if args.check:
                checker.require(False, f"{run.dir}: at least {args.skip_periods + 2} whole periods needed, "
                                       f"the run has {n_whole}")
            continue
        per_period = [MorisonFit(t, fx, u, f, diameter, run.rho0, k / f, (k + 1) / f) for k in range(n_whole)]
        print("  period   Cd (lsq)  Ci (lsq)  Cd (Fourier)  Ci (Fourier)")
        for k, p in enumerate(per_period):
            mark = "" if k >= args.skip_periods else "   (start, not fitted)"
            print(f"  {k + 1:6d}   {p.cd_ls:8.4f}  {p.ci_ls:8.4f}  {p.cd_fourier:12.4f}  {p.ci_fourier:12.4f}{mark}")
        t0, t1 = args.skip_periods / f, n_whole / f
        fit = MorisonFit(t, fx, u, f, diameter, run.rho0, t0, t1)
        lift = fy[(t >= t0) & (t <= t1)]
        scale = 0.5 * run.rho0 * u * u * diameter
        print(f"  periods {args.skip_periods + 1}-{n_whole}: least squares Cd = {fit.cd_ls:.4f} "
              f"({fit.cd_ls / ref['Cd'] - 1:+.2%} against {ref['Cd']:g}), Ci = {fit.ci_ls:.4f} "
              f"({fit.ci_ls / ref['Ci'] - 1:+.2%} against {ref['Ci']:g}); rms residual "
              f"{fit.residual_rms / fit.force_max:.2%} of max |F|")
        print(f"  Fourier averages: Cd = {fit.cd_fourier:.4f} ({fit.cd_fourier / ref['Cd'] - 1:+.2%}), "
              f"Ci = {fit.ci_fourier:.4f} ({fit.ci_fourier / ref['Ci'] - 1:+.2%}); the two fits differ by "
              f"{fit.cd_fourier / fit.cd_ls - 1:+.2%} (Cd) and {fit.ci_fourier / fit.ci_ls - 1:+.2%} (Ci)")
        print(f"  max |F| / (rho0 U^2 D / 2) = {fit.force_max / scale:.4f}; rms transverse force / rms F = "
              f"{np.sqrt(np.mean(lift ** 2)) / np.sqrt(np.mean(fit.force ** 2)):.4f}")
        curves.append((run, fit, u, f, diameter, scale))
        if args.check:
            checker.require(fitted >= 2, f"{run.dir}: {fitted} fitted periods (at least 2)")
            for name, cd, ci in (("least squares", fit.cd_ls, fit.ci_ls), ("Fourier", fit.cd_fourier, fit.ci_fourier)):
                if args.cd_tol is not None:
                    checker.require(abs(cd / ref["Cd"] - 1) <= args.cd_tol,
                                    f"{run.dir}: Cd ({name}) = {cd:.4f} against Dutsch et al.'s {ref['Cd']:g}: "
                                    f"{cd / ref['Cd'] - 1:+.2%} (bound {args.cd_tol:.0%})")
                if args.ci_tol is not None:
                    checker.require(abs(ci / ref["Ci"] - 1) <= args.ci_tol,
                                    f"{run.dir}: Ci ({name}) = {ci:.4f} against Dutsch et al.'s {ref['Ci']:g}: "
                                    f"{ci / ref['Ci'] - 1:+.2%} (bound {args.ci_tol:.0%})")

    if curves and not args.no_figures:
        plt = _pyplot()
        if plt is not None:
            fig, ax = plt.subplots(figsize=(7.0, 4.2), layout="constrained")
            for run, fit, u, f, diameter, scale in curves:
                ax.plot(fit.t * f, fit.force / scale, lw=1.0, label=run.label)
            run, fit, u, f, diameter, scale = curves[0]
            morison = fit.basis @ [ref["Ci"], ref["Cd"]]
            ax.plot(fit.t * f, morison / scale, "k--", lw=1.0,
                    label=f"Morison, Dutsch et al. 1998 (Cd {ref['Cd']:g}, Ci {ref['Ci']:g})")
            ax.plot(fit.t * f, fit.basis @ [fit.ci_ls, fit.cd_ls] / scale, "k:", lw=1.0,
                    label=f"Morison, fitted to {run.label} (Cd {fit.cd_ls:.3f}, Ci {fit.ci_ls:.3f})")
            ax.set_xlabel("t f")
            ax.set_ylabel("F / (rho0 U^2 D / 2)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
            ax.set_title(f"Cylinder oscillating in line, Re = {ref['Re']:g}, KC = {ref['KC']:g}")
            save_figure(plt, fig, os.path.join(curves[0][0].dir, "oscillating_force.png"))
    return checker.report() if args.check else 0


if __name__ == "__main__":
    sys.exit(main())

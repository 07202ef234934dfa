#!/usr/bin/python3
"""Unbounded Stokes flow past a rigid ellipse held fixed in the simple shear u = (G y, 0): the
surface traction by boundary integrals, the reference that surface_tractions.py compares a
run's body-particle tractions with.

The single-layer representation (Pozrikidis 1992, Boundary Integral and Singularity Methods for
Linearized Viscous Flow, ch. 2 and 4): on the surface of a held rigid body
    u_inf(x) = 1 / (4 pi mu) oint G(x - y) . f(y) ds(y),   G_ij = -delta_ij ln r + r_i r_j / r^2,
with f the traction the fluid exerts on the body. f is piecewise constant on N straight panels
(equal steps of the ellipse's parameter), collocated at the panels' midpoints; each panel is
integrated by 8-point Gauss-Legendre, its own panel's logarithm exactly. On a held no-slip
surface the viscous stress has no normal component (the surface's strain rate is zero), so
p = -f . n and the viscous traction is f's tangential part: the torque splits exactly into its
pressure and viscous parts.

Checks (--check): the held circle's torque -2 pi mu G R^2 and the ellipse's Jeffery torque
-2 pi mu G (a^2 sin^2 theta + b^2 cos^2 theta) to 1e-4 relative at N = 400.

    /usr/bin/python3 scenarios/ellipse_shear/held_ellipse_stokes.py [--check] [--a 0.1 --b 0.05 --mu 0.04]
"""
import argparse
import math
import sys

import numpy as np


def held_ellipse(a, b, mu, G=1.0, theta=0.0, N=800):
    """Panels' midpoints (x, y), outward normals (nx, ny), lengths L, the pressure p and the
    tangential traction f_t (along the counterclockwise tangent) on the held ellipse of semi-axes
    a, b turned by theta in u = (G y, 0); returns a dict of arrays."""
    t = np.linspace(0.0, 2.0 * math.pi, N + 1)
    c, s = math.cos(theta), math.sin(theta)
    xe = c * a * np.cos(t) - s * b * np.sin(t)
    ye = s * a * np.cos(t) + c * b * np.sin(t)
    L = np.hypot(np.diff(xe), np.diff(ye))
    tx, ty = np.diff(xe) / L, np.diff(ye) / L
    nx, ny = ty, -tx
    xm, ym = 0.5 * (xe[:-1] + xe[1:]), 0.5 * (ye[:-1] + ye[1:])
    gq, gw = np.polynomial.legendre.leggauss(8)
    A = np.empty((2 * N, 2 * N))
    for j in range(N):
        qx = xe[j] + 0.5 * (gq + 1.0) * (xe[j + 1] - xe[j])
        qy = ye[j] + 0.5 * (gq + 1.0) * (ye[j + 1] - ye[j])
        w = 0.5 * L[j] * gw
        rx, ry = xm[:, None] - qx[None, :], ym[:, None] - qy[None, :]
        r2 = rx * rx + ry * ry
        lnr = 0.5 * np.log(r2)
        gxx, gxy, gyy = (-lnr + rx * rx / r2) @ w, (rx * ry / r2) @ w, (-lnr + ry * ry / r2) @ w
        self_log = -L[j] * (math.log(0.5 * L[j]) - 1.0)  # oint -ln|s| ds over the panel itself
        gxx[j] = self_log + L[j] * tx[j] * tx[j]
        gxy[j] = L[j] * tx[j] * ty[j]
        gyy[j] = self_log + L[j] * ty[j] * ty[j]
        A[0::2, 2 * j], A[0::2, 2 * j + 1] = gxx, gxy
        A[1::2, 2 * j], A[1::2, 2 * j + 1] = gxy, gyy
    rhs = np.zeros(2 * N)
    rhs[0::2] = 4.0 * math.pi * mu * G * ym
    f = np.linalg.solve(A, rhs)
    fx, fy = f[0::2], f[1::2]
    return {"x": xm, "y": ym, "nx": nx, "ny": ny, "L": L, "p": -(fx * nx + fy * ny), "ft": fx * tx + fy * ty}


def panel_torques(sol):
    """Each panel's pressure and viscous torque (per unit depth) of a held_ellipse() solution."""
    x, y, nx, ny, L = sol["x"], sol["y"], sol["nx"], sol["ny"], sol["L"]
    pressure = L * (-sol["p"]) * (x * ny - y * nx)
    viscous = L * sol["ft"] * (x * nx + y * ny)  # r x t with t = (-ny, nx)
    return pressure, viscous


def torques(sol):
    """Total, pressure and viscous torque (per unit depth) of a held_ellipse() solution."""
    pressure, viscous = (np.sum(part) for part in panel_torques(sol))
    return pressure + viscous, pressure, viscous


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--a", type=float, default=0.1, help="semi-axis along the body's x, m")
    ap.add_argument("--b", type=float, default=0.05, help="semi-axis along the body's y, m")
    ap.add_argument("--mu", type=float, default=0.04, help="dynamic viscosity, Pa s")
    ap.add_argument("--panels", type=int, default=800)
    ap.add_argument("--check", action="store_true", help="the circle's and Jeffery's torques to 1e-4")
    args = ap.parse_args()
    if args.a <= 0 or args.b <= 0 or args.mu <= 0 or args.panels < 16:
        print("error: --a, --b and --mu must be positive and --panels at least 16", file=sys.stderr)
        return 2
    ok = True
    if args.check:
        R, mu = 0.1, 0.04
        total = torques(held_ellipse(R, R, mu, N=400))[0]
        exact = -2.0 * math.pi * mu * R * R
        good = abs(total / exact - 1.0) < 1e-4
        ok &= good
        print(f"circle R = {R}: torque {total:+.6e}, exact {exact:+.6e}: {'pass' if good else 'FAIL'}")
    for theta in (0.0, 0.5 * math.pi):
        sol = held_ellipse(args.a, args.b, args.mu, theta=theta, N=400 if args.check else args.panels)
        total, pressure, viscous = torques(sol)
        jeffery = -2.0 * math.pi * args.mu * (args.a**2 * math.sin(theta) ** 2 + args.b**2 * math.cos(theta) ** 2)
        line = (f"ellipse {args.a} x {args.b} m turned {math.degrees(theta):.0f} deg: torque {total:+.5e} N "
                f"(Jeffery {jeffery:+.5e}) = pressure {pressure:+.5e} + viscous {viscous:+.5e}")
        if args.check:
            good = abs(total / jeffery - 1.0) < 1e-4
            ok &= good
            line += f": {'pass' if good else 'FAIL'}"
        print(line)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

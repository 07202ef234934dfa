#!/usr/bin/python3
"""A direct-method run's tractions on a held ellipse (`--set 'bodies[0].motion="fixed"'`),
region by region, against unbounded Stokes flow (held_ellipse_stokes.py), from the run's last
snapshot.

Each body particle's traction is recomputed as the engine's eqs. 16-17 make it: its pressure
and mu (grad V + grad V^T) . n with the one-sided renormalised gradient over all its neighbours
(docs/method.md §3, §7.8; Wendland C2 kernel, h = 2.6 dx0). The surface is cut into 12 equal
parts of the ellipse's parameter angle (0 at the tip on the body's +x axis); per part: the mean
pressure, the tangential and normal viscous traction, and the torque the part gives, beside the
reference's. On a held no-slip surface the normal viscous traction is zero (the surface's strain
rate is), so its value here is the operator's error. The last line gives the torque again with the
viscous traction's tangential part only.

    /usr/bin/python3 scenarios/ellipse_shear/surface_tractions.py RUN_DIR
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from held_ellipse_stokes import held_ellipse, panel_torques, torques  # noqa: E402

PARTS = 12


def part_of(t):
    """The part (0..PARTS-1) of parameter angles t, part 0 centred on t = 0."""
    width = 2.0 * math.pi / PARTS
    return np.floor(np.mod(t + 0.5 * width, 2.0 * math.pi) / width).astype(int) % PARTS


def parameter_angle(lx, ly, a, b):
    """The parameter t of the nearest point (a cos t, b sin t) of the ellipse (Newton)."""
    t = np.arctan2(ly * a, lx * b)
    for _ in range(30):
        ex, ey = a * np.cos(t), b * np.sin(t)
        dxp, dyp = -a * np.sin(t), b * np.cos(t)
        f = (lx - ex) * dxp + (ly - ey) * dyp
        df = -(dxp * dxp + dyp * dyp) - (lx - ex) * a * np.cos(t) - (ly - ey) * b * np.sin(t)
        t = t - f / df
    return t


def perimeter(a, b):
    """The ellipse's perimeter (trapezoid rule; the body particles share it equally)."""
    t = np.linspace(0.0, 2.0 * math.pi, 20001)
    return float(np.trapz(np.hypot(a * np.sin(t), b * np.cos(t)), t))


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run = Path(sys.argv[1])
    meta = json.loads((run / "run.json").read_text())
    case = meta["case"]
    body = case["bodies"][0]
    if body["shape"]["type"] != "ellipse" or case["solid"]["method"] != "direct" or body.get("motion") != "fixed":
        print(f"error: {run}: needs a held ellipse (bodies[0].motion \"fixed\") by the direct method", file=sys.stderr)
        return 2
    dx = case["numerics"]["dx0_m"]
    rho0 = case["fluid"]["density_kg_m3"]
    mu = rho0 * case["fluid"]["nu_m2_s"]
    a, b = body["shape"]["semi_axes_m"]
    h = 2.6 * dx
    x0, x1 = case["domain"]["x_m"]
    period = (x1 - x0) if case["domain"].get("periodic_x") else None
    snap = np.load(run / "snapshots.npy")[-1]
    P = np.load(run / "snapshots" / f"particles_{int(snap['index']):06d}.npy")
    rec = np.load(run / "bodies.npy")[-1]
    cx, cy, theta = float(rec["x"]), float(rec["y"]), float(rec["theta"])
    x, y = P["x"].astype(float), P["y"].astype(float)
    vx, vy, p, rho = (P[k].astype(float) for k in ("vx", "vy", "p", "rho"))
    volume = rho0 * dx * dx / rho
    kind = P["kind"]

    def image(d):
        return d - period * np.round(d / period) if period else d

    rx_all, ry_all = image(x - cx), y - cy
    near = np.nonzero(np.hypot(rx_all, ry_all) < max(a, b) + 2 * h)[0]
    c, s = math.cos(theta), math.sin(theta)
    ref = held_ellipse(a, b, mu, theta=theta, N=800)
    ref_part = part_of(parameter_angle(c * ref["x"] + s * ref["y"], -s * ref["x"] + c * ref["y"], a, b))
    ref_tp, ref_tv = panel_torques(ref)
    body_particles = np.nonzero(kind == 2)[0]
    ds = perimeter(a, b) / len(body_particles)
    dW_over_r = -140.0 / (math.pi * h**4)  # Wendland C2 in 2D: dW/dr / r = this * (1 - q)^3
    rows = [[] for _ in range(PARTS)]
    for i in body_particles:
        rx, ry = image(x[i] - cx), y[i] - cy
        lx, ly = c * rx + s * ry, -s * rx + c * ry
        nlx, nly = lx / a**2, ly / b**2
        nn = math.hypot(nlx, nly)
        nx, ny = (c * nlx - s * nly) / nn, (s * nlx + c * nly) / nn
        tx, ty = -ny, nx
        dxs, dys = image(x[i] - x[near]), y[i] - y[near]
        r = np.hypot(dxs, dys)
        js = (r < h) & (near != i)
        dxs, dys, j = dxs[js], dys[js], near[js]
        wf = volume[j] * dW_over_r * (1.0 - r[js] / h) ** 3
        A = np.array([[np.sum(wf * dxs * dxs), np.sum(wf * dxs * dys)], [np.sum(wf * dxs * dys), np.sum(wf * dys * dys)]])
        dvx, dvy = vx[j] - vx[i], vy[j] - vy[i]
        S = np.array([[np.sum(wf * dxs * dvx), np.sum(wf * dxs * dvy)], [np.sum(wf * dys * dvx), np.sum(wf * dys * dvy)]])
        g = -np.linalg.solve(A, S)  # g[m, n] = d v_n / d x_m (eq. 4 with B = -A^-1)
        txx, tyy, txy = 2 * mu * g[0, 0], 2 * mu * g[1, 1], mu * (g[1, 0] + g[0, 1])
        fvx, fvy = txx * nx + txy * ny, txy * nx + tyy * ny
        ft, fn = fvx * tx + fvy * ty, fvx * nx + fvy * ny
        q = int(part_of(parameter_angle(np.array([lx]), np.array([ly]), a, b))[0])
        rows[q].append((p[i], ft, fn, ds * p[i] * -(rx * ny - ry * nx), ds * (rx * fvy - ry * fvx),
                        ds * ft * (rx * ty - ry * tx)))
    total_ref, pressure_ref, viscous_ref = torques(ref)
    print(f"{run}: dx0 {dx} m, {len(body_particles)} body particles, t = {float(snap['t']):.3f} s; "
          f"torque recorded {float(rec['torque']):+.4e} N, unbounded Stokes {total_ref:+.4e} "
          f"(pressure {pressure_ref:+.4e}, viscous {viscous_ref:+.4e})")
    print(" part(deg) n |  p: run / Stokes  | tau_t: run / Stokes | tau_n: run | torque p: run / Stokes | torque visc: run / Stokes")
    sums = np.zeros(5)
    for k in range(PARTS):
        R = np.array(rows[k]).reshape(-1, 6)
        sel = ref_part == k
        sums += [R[:, 3].sum(), ref_tp[sel].sum(), R[:, 4].sum(), ref_tv[sel].sum(), R[:, 5].sum()]
        print(f" {k * 360 / PARTS:6.0f} {len(R):4d} | {R[:, 0].mean():+.4f} / {ref['p'][sel].mean():+.4f} | "
              f"{R[:, 1].mean():+.4f} / {ref['ft'][sel].mean():+.4f} | {R[:, 2].mean():+.4f} | "
              f"{R[:, 3].sum():+.2e} / {ref_tp[sel].sum():+.2e} | {R[:, 4].sum():+.2e} / {ref_tv[sel].sum():+.2e}")
    print(f" torque: pressure {sums[0]:+.4e} (Stokes {sums[1]:+.4e}), viscous {sums[2]:+.4e} (Stokes {sums[3]:+.4e}), "
          f"total {sums[0] + sums[2]:+.4e}; with the viscous traction's tangential part only {sums[0] + sums[4]:+.4e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

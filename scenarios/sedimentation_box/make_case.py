#!/usr/bin/env python3
"""Writes case.json: 100 bodies of four shapes settling in a closed box of fluid.

Usage: make_case.py [OUT]   (default: case.json next to this script)

The bodies sit on a jittered 10 x 10 lattice (seeded, so the file is reproducible), cycling
through circle, ellipse, rounded rectangle and hexagon, each with about the same area as a disk
of radius 1.25 mm, at random angles; densities 1100-1500 kg/m^3 in a fluid a hundred times as viscous
as water, so that the bodies settle at a few cm/s (Reynolds numbers about one, Mach numbers below
0.1 at c = 1 m/s) and the fluid's motion dies out within the run (its slowest mode decays at
2 nu (pi / width)^2 = 1.3 /s). The contact force is raised to 100 net weights: a body at the
bottom of the pile carries the weight of the ten rows above it, more than the default 10 net
weights can hold off (which lets the pile squeeze the fluid out from under it), its range to
3 dx0 (a flat side resting within 2 dx0 of the floor leaves one particle layer of fluid under it,
which the direct method does not survive), and the contact has Coulomb friction 0.5: without it
the pile has no angle of repose and keeps creeping (docs/validation/sedimentation_box.md 7.5). Eq. 13's viscous
term is dropped at the box's four corner particles: with it the run stops at t = 1.85 s at a
bottom corner (docs/method.md §7.7). Every body has at least 4 spacings on its smallest feature (half its thickness), and
`ibsph check` finds every gap at least dx0 at the start.
"""
import json
import math
import os
import random
import sys

R = 1.25e-3          # m, the size every shape is scaled to (a disk of this radius)
DX0 = 2.5e-4         # m: R / 5
WIDTH, HEIGHT = 0.041, 0.045
PITCH = 3.9e-3       # m, lattice spacing of the body centres
rng = random.Random(2026)


def shape(k):
    kind = k % 4
    if kind == 0:
        return {"type": "circle", "radius_m": R}
    if kind == 1:   # aspect 1.5, the area of the disk: a b = R^2
        return {"type": "ellipse", "semi_axes_m": [R * math.sqrt(1.5), R / math.sqrt(1.5)]}
    if kind == 2:   # 2.4 R x 1.6 R, rounded corners
        return {"type": "rectangle", "size_m": [2.4 * R, 1.6 * R], "corner_radius_m": 0.3 * R}
    side = R * 1.1  # hexagon of circumradius 1.1 R
    return {"type": "polygon",
            "vertices_m": [[round(side * math.cos(math.pi / 3 * i), 9), round(side * math.sin(math.pi / 3 * i), 9)]
                           for i in range(6)]}


bodies = []
for row in range(10):
    for col in range(10):
        k = 10 * row + col
        x = WIDTH / 2 + (col - 4.5) * PITCH + rng.uniform(-0.2, 0.2) * 1e-3
        y = HEIGHT - 0.004 - row * PITCH + rng.uniform(-0.2, 0.2) * 1e-3
        bodies.append({"shape": shape(k), "density_kg_m3": round(rng.uniform(1100, 1500), 1),
                       "position_m": [round(x, 7), round(y, 7)], "angle_rad": round(rng.uniform(0, math.pi), 5)})

case = {
    "ibsph_case": 1,
    "name": "sedimentation_box",
    "description": "100 bodies (circles, ellipses, rounded rectangles, hexagons) settling in a closed 4.1 x 4.5 cm box; written by make_case.py",
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-4, "sound_speed_m_s": 1.0},
    "domain": {"x_m": [0, WIDTH], "y_m": [0, HEIGHT]},
    "walls": [{"type": "box"}],
    "gravity_m_s2": [0, -9.81],
    "bodies": bodies,
    "contact": {"force_net_weights": 100, "range_dx0": 3, "friction": 0.5},
    "numerics": {"dx0_m": DX0, "corner_viscous_term": False},
    "output": {"record_interval_s": 0.01, "snapshot_interval_s": 0.1},
    "t_end_s": 30.0,
}
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "case.json")
with open(out, "w") as f:
    json.dump(case, f, indent=1)
    f.write("\n")
print(f"wrote {out}")

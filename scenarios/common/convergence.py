"""Observed order of convergence and Richardson extrapolation from three solutions.

The three-grid procedure of Celik, Ghia, Roache, Freitas, Coleman & Raad (2008), "Procedure for
estimation and reporting of uncertainty due to discretization in CFD applications", J. Fluids Eng.
130, 078001: for solutions f1, f2, f3 on spacings h1 < h2 < h3 (ratios r21 = h2 / h1,
r32 = h3 / h2, not necessarily equal), with e21 = f2 - f1, e32 = f3 - f2 and s = sign(e32 / e21),
the observed order p solves

    p = | ln |e32 / e21| + q(p) | / ln r21,   q(p) = ln((r21^p - s) / (r32^p - s)),

by fixed-point iteration from q = 0; the extrapolated value is f_ext = (r21^p f1 - f2) / (r21^p - 1)
and the fine-grid convergence index GCI21 = 1.25 |(f1 - f2) / f1| / (r21^p - 1). With s < 0 the
convergence is oscillatory: the procedure still gives numbers, but they are not an extrapolation;
`Extrapolation.monotone` says so and its text gives only the three values' spread.

The same functions serve any small parameter in place of h: for the weakly compressible sound-speed
error, h = 1 / c (an error in Ma^2 shows as p = 2).
"""
import math


class Extrapolation:
    """The result of `three_grid`: order p, extrapolated value, GCI21 (relative), monotone flag."""

    def __init__(self, order, value, gci, monotone, converged, spread=float("nan")):
        self.order = order
        self.value = value
        self.gci = gci
        self.monotone = monotone
        self.converged = converged
        self.spread = spread  # (max - min) / |finest| of the three values

    # Below this observed order the extrapolation's distance from the finest value, 1 / (r^p - 1)
    # times their difference, is many times that difference: no estimate.
    min_order = 0.5

    @property
    def usable(self):
        """Monotone, converged and of an order the extrapolation can stand on."""
        return self.monotone and self.converged and self.order >= self.min_order

    def text(self, fmt="{:.5g}"):
        if self.converged and self.monotone and self.order < self.min_order:
            return (f"observed order {self.order:.2f} (below {self.min_order}): no extrapolation; the three values "
                    f"within {self.spread:.2%} of the finest")
        if not self.monotone:
            # The differences change sign: no trend to extrapolate, only the values' spread.
            return f"oscillatory, no extrapolation: the three values within {self.spread:.2%} of the finest"
        if not self.converged:
            return "no observed order (the fixed point did not converge)"
        return f"extrapolated {fmt.format(self.value)}, observed order {self.order:.2f}, GCI {self.gci:.2%}"


def three_grid(h, f, iterations=200, tolerance=1e-12):
    """Celik et al. (2008) from three (h, f) pairs in any order; h must be distinct and positive."""
    if len(h) != 3 or len(f) != 3:
        raise ValueError("three_grid needs exactly three spacings and three values")
    pairs = sorted(zip(h, f))
    (h1, f1), (h2, f2), (h3, f3) = pairs
    if not 0 < h1 < h2 < h3:
        raise ValueError(f"spacings must be positive and distinct: {h1}, {h2}, {h3}")
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    spread = (max(f1, f2, f3) - min(f1, f2, f3)) / abs(f1) if f1 != 0 else float("nan")
    if e21 == 0 or e32 == 0:
        return Extrapolation(float("nan"), f1, 0.0, True, False, spread)
    s = 1.0 if e32 / e21 > 0 else -1.0
    ratio = math.log(abs(e32 / e21))
    p, converged = abs(ratio) / math.log(r21), False
    for _ in range(iterations):
        a, b = r21 ** p - s, r32 ** p - s
        if a <= 0 or b <= 0:
            break
        new = abs(ratio + math.log(a / b)) / math.log(r21)
        if abs(new - p) <= tolerance * max(1.0, new):
            p, converged = new, True
            break
        p = new
    if not converged or p == 0:
        return Extrapolation(p, f1, float("nan"), s > 0, False, spread)
    rp = r21 ** p
    value = (rp * f1 - f2) / (rp - 1)
    gci = 1.25 * abs((f1 - f2) / f1) / (rp - 1) if f1 != 0 else float("nan")
    return Extrapolation(p, value, gci, s > 0, True, spread)


def two_grid(h, f, order):
    """Richardson's extrapolation from two (h, f) pairs with an assumed order."""
    (h1, f1), (h2, f2) = sorted(zip(h, f))
    rp = (h2 / h1) ** order
    return (rp * f1 - f2) / (rp - 1)


def extrapolate_rows(rows, key, value):
    """three_grid over the three smallest `key(row)` (a spacing, or 1 / c) of the rows whose
    `value(row)` is finite; None with fewer than three."""
    usable = sorted((r for r in rows if math.isfinite(value(r))), key=key)
    if len(usable) < 3:
        return None
    three = usable[:3]
    return three_grid([key(r) for r in three], [value(r) for r in three])


def solid_label(case):
    """The solid-boundary method of a run's case: 'direct', or 'ib' with its marker retraction,
    spacing and sweeps (each a separate group in a study)."""
    solid = case["solid"]
    if solid["method"] != "ib":
        return solid["method"]
    ib = solid.get("ib", {})
    sweeps = ib.get("sweeps", 1)
    return (f"ib (markers {ib.get('marker_retraction_dx0', 0.75):g} dx0 in, {ib.get('marker_spacing_dx0', 1.0):g} dx0 "
            f"apart, {sweeps} sweep{'s' if sweeps != 1 else ''})")


def study_label(method, c=None, dx0=None):
    """'method, c = ... m/s' or 'method, dx0 = ... m': the name of a group of a study."""
    parts = [method] + ([f"c = {c:g} m/s"] if c is not None else []) + ([f"dx0 = {dx0:.4g} m"] if dx0 else [])
    return ", ".join(parts)


def study_groups(rows):
    """Rows with .method, .c and .dx0, grouped two ways: by method and c, each group coarsest
    first (the resolution studies), and by method and dx0, each by increasing c, only where c
    takes at least two values (the sound-speed studies). Two dicts {label: [rows]}."""
    by_resolution, by_sound_speed = {}, {}
    for r in sorted(rows, key=lambda r: (r.method, r.c, -r.dx0)):
        by_resolution.setdefault(study_label(r.method, c=r.c), []).append(r)
    for r in sorted(rows, key=lambda r: (r.method, -r.dx0, r.c)):
        by_sound_speed.setdefault(study_label(r.method, dx0=r.dx0), []).append(r)
    return by_resolution, {k: v for k, v in by_sound_speed.items() if len({r.c for r in v}) >= 2}

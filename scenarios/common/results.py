"""Reading run folders and reference files, comparing, checking and plotting: shared by the scenarios'
analysis scripts (numpy; matplotlib for the figures).

A run folder (README, "Outputs") holds run.json, bodies.npy, snapshots.npy and
snapshots/particles_NNNNNN.npy; nothing here depends on the engine beyond that layout.
"""
import json
import os
import sys

import numpy as np


def load_reference_csv(path):
    """A reference file: '#' comment lines (source and set-up), a header line, then two columns."""
    with open(path) as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    data = np.array([[float(v) for v in line.split(",")] for line in rows[1:]])
    return data[:, 0], data[:, 1]


# Every run folder read by this process, so that --check can refuse one that blew up whatever
# the script measured on it (Checker.report).
_LOADED_RUNS = []


class Run:
    """One output folder: meta (run.json), case (its resolved case), bodies (bodies.npy rows of one
    body), label."""

    def __init__(self, run_dir, body=0):
        self.dir = run_dir
        with open(os.path.join(run_dir, "run.json")) as f:
            self.meta = json.load(f)
        _LOADED_RUNS.append(self)
        self.case = self.meta["case"]
        rows = np.load(os.path.join(run_dir, "bodies.npy"))
        self.all_bodies = rows
        self.bodies = rows[rows["body"] == body]
        if len(self.bodies) == 0 and len(self.case.get("bodies", [])) > 0:
            raise SystemExit(f"error: {run_dir}/bodies.npy has no rows for body {body}")
        self.label = f"{self.method}, dx0 = {self.dx0:.3g} m"

    @property
    def method(self):
        return self.case["solid"]["method"]

    @property
    def dx0(self):
        return self.case["numerics"]["dx0_m"]

    def extent(self, axis):
        """(min, max) of the domain along 'x' or 'y'; a periodic length rounded to whole dx0, as the
        engine lays it out."""
        low, high = self.case["domain"][f"{axis}_m"]
        if self.case["domain"][f"periodic_{axis}"]:
            high = low + round((high - low) / self.dx0) * self.dx0
        return low, high

    def length(self, axis):
        low, high = self.extent(axis)
        return high - low

    def period(self, axis):
        """The periodic length along `axis`, or None."""
        return self.length(axis) if self.case["domain"][f"periodic_{axis}"] else None

    @property
    def rho0(self):
        return self.case["fluid"]["density_kg_m3"]

    @property
    def nu(self):
        """Kinematic viscosity [m^2/s], as the case gives it (nu, or mu / rho0)."""
        fluid = self.case["fluid"]
        return fluid["nu_m2_s"] if "nu_m2_s" in fluid else fluid["mu_Pa_s"] / fluid["density_kg_m3"]

    @property
    def fluid(self):
        """fluid.npy: one row per record (t, mass, momentum_x/y, kinetic_energy, max_speed, mean/min/max
        density, particles, entered_mass, left_mass)."""
        return np.load(os.path.join(self.dir, "fluid.npy"))

    def radius(self, body=0):
        """Radius of a circular body, or None."""
        shape = self.case["bodies"][body]["shape"] if body < len(self.case.get("bodies", [])) else {}
        return shape.get("radius_m") if shape.get("type") == "circle" else None

    @property
    def t(self):
        return self.bodies["t"]

    def snapshot(self, index=None):
        """(index, t, particle records) of snapshot `index` (None: the last; negative: from the end)."""
        table = np.load(os.path.join(self.dir, "snapshots.npy"))
        if len(table) == 0:
            raise SystemExit(f"error: {self.dir} has no snapshots")
        position = len(table) - 1 if index is None else (index if index >= 0 else len(table) + index)
        if not 0 <= position < len(table):
            raise SystemExit(f"error: {self.dir} has snapshots 0 to {len(table) - 1}, not {index}")
        row = table[position]
        particles = np.load(os.path.join(self.dir, "snapshots", f"particles_{int(row['index']):06d}.npy"))
        return int(row["index"]), float(row["t"]), particles

    def body_states_at(self, t):
        """{body: (x, y, theta)} at time t, linear in time between the body records."""
        out = {}
        for k in np.unique(self.all_bodies["body"]):
            rows = self.all_bodies[self.all_bodies["body"] == k]
            out[int(k)] = tuple(float(np.interp(t, rows["t"], rows[f])) for f in ("x", "y", "theta"))
        return out


def body_outline(shape, n=256):
    """n counter-clockwise points on a case's shape (bodies[].shape), in the body frame about its
    centroid: circle, ellipse, rectangle with rounded corners (the inner rectangle grown by the
    corner radius), convex polygon (its vertices, re-centred on the centroid as the engine does)."""
    s = np.linspace(0, 2 * np.pi, n, endpoint=False)
    d = np.stack([np.cos(s), np.sin(s)], axis=1)
    kind = shape["type"]
    if kind == "circle":
        return shape["radius_m"] * d
    if kind == "ellipse":
        return d * np.array(shape["semi_axes_m"])
    if kind == "rectangle":
        w, h = shape["size_m"]
        rc = shape.get("corner_radius_m", 0.0)
        return np.sign(d) * np.array([w / 2 - rc, h / 2 - rc]) + rc * d
    if kind == "polygon":
        v = np.array(shape["vertices_m"], dtype=float)
        x, y = v[:, 0], v[:, 1]
        cross = x * np.roll(y, -1) - np.roll(x, -1) * y
        area = cross.sum() / 2
        centroid = np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (6 * area)
        v = v - centroid
        return v if area > 0 else v[::-1]
    raise SystemExit(f"error: unknown shape type {kind!r}")


def placed_outline(points, x, y, theta):
    """Body-frame outline points turned by theta and moved to (x, y)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([x + c * points[:, 0] - s * points[:, 1], y + s * points[:, 0] + c * points[:, 1]], axis=1)


def wendland_quintic(r, h):
    """The engine's kernel (kernels/wendland.hpp), the Wendland quintic of support h without its
    normalisation (which cancels in a Shepard average): (1 - q)^4 (1 + 4 q), q = r / h <= 1."""
    q = np.clip(r / h, 0.0, 1.0)
    return (1 - q) ** 4 * (1 + 4 * q)


def sph_sample(particles, points, dx0, fields=("vx", "vy"), kinds=(0, 1, 2), period=(None, None)):
    """Shepard (kernel-weighted) averages of `fields` of a snapshot at `points` (N x 2), over the
    particles of `kinds` within the engine's support h = 2.6 dx0 (walls carry their prescribed
    velocity, so points next to a wall see it). period = (Lx or None, Ly or None) for periodic
    directions. Returns {field: array of N}."""
    h = 2.6 * dx0
    keep = np.isin(particles["kind"], kinds)
    x, y = particles["x"][keep], particles["y"][keep]
    values = {f: particles[f][keep] for f in fields}
    out = {f: np.empty(len(points)) for f in fields}
    for k, (px, py) in enumerate(points):
        dx, dy = x - px, y - py
        if period[0]:
            dx -= period[0] * np.round(dx / period[0])
        if period[1]:
            dy -= period[1] * np.round(dy / period[1])
        w = wendland_quintic(np.hypot(dx, dy), h)
        total = w.sum()
        for f in fields:
            out[f][k] = (w * values[f]).sum() / total if total > 0 else np.nan
    return out


def force_coefficients(run, body=0):
    """(t, c_D, c_L, U, D) of a body in a channel fed by an open-boundary inflow:
    c = 2 F / (rho0 U^2 D) with F per unit depth (bodies.npy fx, fy), U the inflow's mean speed
    (2/3 of the centre-line speed for a parabolic profile) and D the body's diameter (circles)."""
    inflow = next(b for b in run.case["open_boundaries"] if b["type"] == "inflow")
    mean_speed = inflow["speed_m_s"] * (2.0 / 3.0 if inflow.get("profile", "uniform") == "parabolic" else 1.0)
    diameter = 2 * run.radius(body)
    rows = run.all_bodies[run.all_bodies["body"] == body]
    scale = 0.5 * run.rho0 * mean_speed ** 2 * diameter
    return rows["t"], rows["fx"] / scale, rows["fy"] / scale, mean_speed, diameter


def plot_force_coefficients(curves, bands, limits, title, out):
    """c_D and c_L against time, one curve per (label, t, c_D, c_L), over the reference bands
    {"cD": (low, high, label), "cL": (low, high)}; limits {"cD": (lo, hi), "cL": (lo, hi)}. Returns
    the path written, or None without matplotlib."""
    plt = _pyplot()
    if plt is None:
        return None
    fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 5.2), sharex=True, layout="constrained")
    for label, t, cd, cl in curves:
        a.plot(t, cd, lw=0.7, label=label)
        b.plot(t, cl, lw=0.7, label=label)
    a.axhspan(bands["cD"][0], bands["cD"][1], color="k", alpha=0.2, label=bands["cD"][2])
    b.axhspan(bands["cL"][0], bands["cL"][1], color="k", alpha=0.2)
    a.set_ylim(*limits["cD"])
    b.set_ylim(*limits["cL"])
    a.set_ylabel("c_D")
    b.set_ylabel("c_L")
    b.set_xlabel("t [s]")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    a.legend(fontsize=7)
    a.set_title(title)
    return save_figure(plt, fig, out)


def analysis_parser(doc):
    """The command line every analysis script starts from: RUN_DIR ..., --check, --no-figures."""
    import argparse
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="output folders")
    parser.add_argument("--check", action="store_true", help="test the bounds; exit 1 naming every violation")
    parser.add_argument("--no-figures", action="store_true", help="write no figures")
    return parser


def save_figure(plt, fig, path):
    """Writes `fig` to `path` and says so."""
    fig.savefig(path, dpi=150)
    plt.close(fig)
    print(f"wrote {path}")
    return path


def load_runs(run_dirs, body=0):
    """Runs labelled by run.json's method and dx0; the folder name is added where labels repeat."""
    runs = [Run(d, body) for d in run_dirs]
    repeated = [sum(o.label == r.label for o in runs) > 1 for r in runs]
    for r, rep in zip(runs, repeated):
        if rep:
            r.label += f" ({os.path.basename(os.path.normpath(r.dir))})"
    return runs


class Comparison:
    """A run's quantity against a reference at the reference times the run covers.

    deviation(run, ref) gives the compared number (e.g. (run - ref) / H, or relative); `max` and
    `rms` are of its absolute value over the covered reference times."""

    def __init__(self, t_ref, ref, t_run, run, deviation):
        self.t_ref_all = t_ref
        covered = (t_ref >= t_run[0]) & (t_ref <= t_run[-1])
        self.t = t_ref[covered]
        self.ref = ref[covered]
        self.run = np.interp(self.t, t_run, run)
        self.dev = deviation(self.run, self.ref)
        self.n_covered, self.n_total = int(covered.sum()), len(t_ref)
        self.run_start, self.run_end = float(t_run[0]), float(t_run[-1])
        span = t_ref[-1] - t_ref[0]
        overlap = min(self.run_end, t_ref[-1]) - max(self.run_start, t_ref[0])
        self.fraction = max(0.0, min(1.0, overlap / span)) if span > 0 else float(self.n_covered == self.n_total)
        self.max = float(np.max(np.abs(self.dev))) if len(self.dev) else float("nan")
        self.rms = float(np.sqrt(np.mean(self.dev ** 2))) if len(self.dev) else float("nan")

    def summary_text(self, what):
        """'max ..., rms ...' of |deviation| (`what` names it), or that no reference time is covered."""
        if not len(self.dev):
            return "no reference time covered: no deviation"
        return f"{what} at the {self.n_covered} covered reference times: max {self.max:.4f}, rms {self.rms:.4f}"

    def coverage_text(self):
        return (f"the run covers t = {self.run_start:.4g} to {self.run_end:.4g} s: {self.n_covered} of "
                f"{self.n_total} reference times, {self.fraction:.1%} of the reference range "
                f"{self.t_ref_all[0]:.4g} to {self.t_ref_all[-1]:.4g} s")


def print_comparison(c, header, row):
    """A table: header line, then row(t, run, ref, dev) for every covered reference time."""
    print("  " + header)
    for values in zip(c.t, c.run, c.ref, c.dev):
        print("  " + row(*values))
    print(f"  {c.coverage_text()}")


def parse_bound(text):
    """A check bound from the command line: a number, or 'off' to skip that check."""
    if text.strip().lower() in ("off", "none"):
        return None
    value = float(text)
    if not value >= 0:
        raise ValueError(f"{text}: a bound must be >= 0 or 'off'")
    return value


def parse_times(text):
    """Comma-separated times [s]."""
    return [float(v) for v in text.split(",") if v.strip()]


class Checker:
    """Collects the outcome of --check; report() prints every violation and returns the exit code."""

    def __init__(self):
        self.failures = []
        self.passed = []

    def require(self, ok, what):
        (self.passed if ok else self.failures).append(what)

    def covers(self, run, t, what):
        """The run must reach time t; records a failure (and returns False) if it does not."""
        ok = run.t[0] <= t <= run.t[-1]
        if not ok:
            self.failures.append(f"{run.dir}: {what} needs t = {t:.4g} s, but the run covers only t = "
                                 f"{run.t[0]:.4g} to {run.t[-1]:.4g} s (status {run.meta['status']})")
        return ok

    def report(self):
        # A run that blew up fails --check: what was measured before the blow-up may be within its
        # bounds, but the case did not run (its figures stop where the engine stopped it).
        for run in {run.dir: run for run in _LOADED_RUNS}.values():
            if run.meta.get("status") == "blew up":
                self.failures.append(f"{run.dir}: the run blew up ({run.meta.get('error', 'no error recorded')})")
        for what in self.passed:
            print(f"check passed: {what}")
        for what in self.failures:
            print(f"CHECK FAILED: {what}", file=sys.stderr)
        if self.failures:
            print(f"check: {len(self.failures)} of {len(self.failures) + len(self.passed)} checks failed",
                  file=sys.stderr)
            return 1
        print(f"check: all {len(self.passed)} checks passed")
        return 0


def _pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        print("matplotlib not available: no figures", file=sys.stderr)
        return None


def plot_against_reference(reference, reference_label, curves, xlabel, ylabel, out, title=None):
    """A figure of run curves [(label, t, value)] over the reference points (t, value); returns the
    path written, or None without matplotlib."""
    plt = _pyplot()
    if plt is None:
        return None
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(reference[0], reference[1], "ko", mfc="none", label=reference_label)
    for label, t, value in curves:
        ax.plot(t, value, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def plot_snapshots(runs, index, colour, out, period_x=None):
    """One panel per run of a particle snapshot: fluid particles coloured by `colour` ('speed' [m/s]
    or 'p' [Pa], one colour scale for all panels), wall particles grey, body surface particles
    dark grey, and each body's outline (its shape at the body's position and angle at the
    snapshot's time; with period_x [m], also its periodic images). Returns the path, or None."""
    plt = _pyplot()
    if plt is None:
        return None
    from matplotlib.patches import Polygon

    shots = [r.snapshot(index) for r in runs]

    def value(p):
        return np.hypot(p["vx"], p["vy"]) if colour == "speed" else p["p"]

    fluid_values = np.concatenate([value(p[p["kind"] == 0]) for _, _, p in shots])
    if colour == "speed":
        vmin, vmax, cmap = 0.0, float(np.max(fluid_values)) if len(fluid_values) else 1.0, "viridis"
    else:  # pressure: the central 98 %, so that a few particles at a wall do not flatten the rest
        vmin, vmax = (np.percentile(fluid_values, [1, 99]) if len(fluid_values) else (0.0, 1.0))
        cmap = "coolwarm"
    if not vmax > vmin:
        vmax = vmin + 1e-12

    all_x = np.concatenate([p["x"] for _, _, p in shots])
    all_y = np.concatenate([p["y"] for _, _, p in shots])
    width, height = np.ptp(all_x) or 1.0, np.ptp(all_y) or 1.0
    wide = width > height
    n = len(runs)
    panel = (9.0, 9.0 * height / width) if wide else (5.0 * width / height, 5.0)
    panel = (max(panel[0], 2.5), max(panel[1], 1.5))
    fig, axes = plt.subplots(n if wide else 1, 1 if wide else n,
                             figsize=(panel[0] * (1 if wide else n) + 1.2, (panel[1] + 1.0) * (n if wide else 1)),
                             squeeze=False, layout="constrained")
    axes = axes.ravel()
    image = None
    for ax, run, (k, t, p) in zip(axes, runs, shots):
        dx = run.dx0
        points_per_m = 72.0 * (panel[0] if wide else panel[0] - 0.5) / width
        size = max(0.02, (1.15 * dx * points_per_m) ** 2)  # a little over dx0: no gaps on a lattice
        fluid, wall, body = p["kind"] == 0, p["kind"] == 1, p["kind"] == 2
        image = ax.scatter(p["x"][fluid], p["y"][fluid], c=value(p[fluid]), s=size, marker="s", linewidths=0,
                           cmap=cmap, vmin=vmin, vmax=vmax)
        ax.scatter(p["x"][wall], p["y"][wall], s=size, marker="s", linewidths=0, color="0.6")
        ax.scatter(p["x"][body], p["y"][body], s=size, marker="s", linewidths=0, color="0.35")
        for body, (cx, cy, theta) in run.body_states_at(t).items():
            points = placed_outline(body_outline(run.case["bodies"][body]["shape"]), cx, cy, theta)
            images = [0.0] if period_x is None else [-period_x, 0.0, period_x]
            for shift in images:
                ax.add_patch(Polygon(points + np.array([shift, 0.0]), closed=True, fill=False, color="k", lw=1.0))
        ax.set_xlim(all_x.min() - dx, all_x.max() + dx)
        ax.set_ylim(all_y.min() - dx, all_y.max() + dx)
        ax.set_aspect("equal")
        ax.set_title(f"{run.label}\nsnapshot {k}, t = {t:.4g} s", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    label = "|V| [m/s]" if colour == "speed" else "p [Pa]"
    fig.colorbar(image, ax=list(axes), label=label, shrink=0.9)
    fig.savefig(out, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return out

"""Reading a run folder and a reference file: shared by the scenarios' analysis scripts (numpy only)."""
import json
import os

import numpy as np


def load_reference_csv(path):
    """A reference file: '#' comment lines (source and set-up), a header line, then two columns."""
    with open(path) as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    data = np.array([[float(v) for v in line.split(",")] for line in rows[1:]])
    return data[:, 0], data[:, 1]


def load_run(run_dir, body=0):
    """(run.json as a dict, bodies.npy rows of one body, a label 'method, dx0 = ...')."""
    with open(os.path.join(run_dir, "run.json")) as f:
        meta = json.load(f)
    rows = np.load(os.path.join(run_dir, "bodies.npy"))
    rows = rows[rows["body"] == body]
    label = f'{meta["parameters"]["method"]}, dx0 = {meta["parameters"]["dx_m"]:.3g} m'
    return meta, rows, label


def plot_against_reference(reference, reference_label, curves, xlabel, ylabel, out):
    """A figure of run curves [(label, t, value)] over the reference points (t, value); returns False
    without matplotlib."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(reference[0], reference[1], "ko", mfc="none", label=reference_label)
    for label, t, value in curves:
        ax.plot(t, value, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return True

#!/usr/bin/env python3
"""Plots of `ssmkit control` / `ssmkit run` results: the tip's tracking against time at the largest
amplitude for the SSM-ROM and the linear-ROM designs on the full model, and the full-model tracking
error against the reference amplitude for both designs (designs whose fit failed or whose loop
diverged are left out and named in the legend).
Usage: plot_control.py DIR   (reads DIR/results.json, DIR/tracking.csv; writes DIR/tracking.png,
DIR/error_vs_amplitude.png). Exit status 3 when matplotlib is missing (the caller then reports the
plots as skipped)."""
import csv
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(3)


def number(text):
    try:
        value = float(text)
    except ValueError:
        return math.nan
    return value


def main():
    folder = sys.argv[1]
    with open(os.path.join(folder, "results.json")) as f:
        r = json.load(f)
    with open(os.path.join(folder, "tracking.csv")) as f:
        rows = list(csv.DictReader(f))
    t = [number(x["t"]) for x in rows]
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    ax.plot(t, [number(x["reference"]) for x in rows], "k--", lw=1.0, label="reference z*(t)")
    for key, label, style in (("y_ssm", "SSM-ROM design", "C0-"), ("y_linear", "linear-ROM design", "C3-")):
        ys = [number(x[key]) for x in rows]
        if any(not math.isnan(y) for y in ys):
            ax.plot(t, ys, style, lw=1.0, label=label + " (full model)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tip displacement (m)")
    ax.set_title(f"{r['dof']} DOF, A = {r['tracking_csv']['reference_amplitude']:g} m, SSM order {r['ssm_order']}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "tracking.png.tmp.png"), dpi=120)
    os.replace(os.path.join(folder, "tracking.png.tmp.png"), os.path.join(folder, "tracking.png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    amplitudes = r["reference_amplitude"]
    for key, label, style in (("rmse_rel_ssm", "SSM-ROM design", "o-"), ("rmse_rel_linear", "linear-ROM design", "s-")):
        pts = [(a, 100 * e) for a, e in zip(amplitudes, r[key]) if e is not None]
        failed = [a for a, e in zip(amplitudes, r[key]) if e is None]
        if pts:
            ax.loglog([p[0] for p in pts], [max(p[1], 1e-6) for p in pts], style,
                      label=label + (f" (failed at A = {', '.join(f'{a:g}' for a in failed)})" if failed else ""))
    ax.axhline(2, color="gray", ls=":", lw=1, label="2 %")
    ax.set_xlabel("reference amplitude A (m)")
    ax.set_ylabel("full-model tracking RMSE (% of A)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "error_vs_amplitude.png.tmp.png"), dpi=120)
    os.replace(os.path.join(folder, "error_vs_amplitude.png.tmp.png"), os.path.join(folder, "error_vs_amplitude.png"))
    plt.close(fig)


if __name__ == "__main__":
    main()

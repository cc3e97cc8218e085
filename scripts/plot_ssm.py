#!/usr/bin/env python3
"""Plots of `ssmkit ssm` results: backbone and forced response curve (FRC) of a 2-D SSM.

    python3 scripts/plot_ssm.py OUTDIR

Reads from OUTDIR (CSV with a header line; the order of the columns does not matter):
    backbone.csv    amplitude,frequency_rad_s,damping          -> backbone.png (frequency and damping vs amplitude)
    frc.csv         omega_rad_s,amplitude,stable,branch        -> frc.png (solid stable, dashed unstable, each branch
                                                                  drawn separately; the backbone overlaid if present)
    validation.csv  omega_rad_s,amplitude_rom,amplitude_full   -> full-model points as markers on frc.png (optional)
`stable` is 1/0 or true/false; `branch` is an integer id, points of a branch in curve order.
A 2m-D SSM (columns w_abs_mode<k> present) adds, per point, one column per output between `branch` and the
first w_abs_mode column; then
    frc.csv          ... one panel per output in frc.png (solid stable, dashed unstable, every branch)
    bifurcations.csv order,type,omega_rad_s,amplitude   -> markers (type 0 fold, 1 Hopf, 2 branch point) of the
                                                          highest order, at the first output's panel
    backbone.csv     frequency_rad_s,amplitude,branch,<outputs>,w_abs_mode<k>... -> backbone.png: every branch, one
                                                          panel per output (labels from results.json's families)
    amplitude_curve_K.csv  order,omega_rad_s,eps,amplitude,stable,branch   -> amplitude_curve_K.png: the output row's
                                                          amplitude against eps at fixed Omega, highest order (any SSM)
Each PNG is written to a temporary name in OUTDIR and renamed into place, so a reader never sees half a file.
Exit status: 0 done, 1 bad or missing input (message on stderr), 2 usage, 3 no matplotlib for this interpreter.
"""
import csv
import math
import os
import sys
import tempfile

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:  # exit code 3: this interpreter has no matplotlib (the caller tries another)
    print("plot_ssm.py: matplotlib is not available for " + sys.executable, file=sys.stderr)
    sys.exit(3)


class InputError(Exception):
    pass


def parse_bool(text, path, row):
    t = text.strip().lower()
    if t in ("1", "true", "yes"):
        return True
    if t in ("0", "false", "no"):
        return False
    raise InputError("%s, row %d: stable = %r: expected 1/0 or true/false" % (path, row, text))


def read_csv(path, columns):
    """Columns by name as lists of floats (missing columns and non-numbers are reported by name)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r]
    if not rows:
        raise InputError("%s: empty file, expected a header with %s" % (path, ",".join(columns)))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError("%s: header %s lacks column(s) %s" % (path, ",".join(header), ",".join(missing)))
    out = {c: [] for c in columns}
    for n, r in enumerate(rows[1:], start=2):
        for c in columns:
            text = r[header.index(c)] if header.index(c) < len(r) else ""
            if c == "stable":
                out[c].append(parse_bool(text, path, n))
                continue
            try:
                out[c].append(float(text))
            except ValueError:
                raise InputError("%s, row %d: %s = %r: expected a number" % (path, n, c, text))
    return out


def finish_amplitude_axes(ax, xlabel, title, fontsize=7):
    """An amplitude plot's labels, title, light grid and legend."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel("amplitude")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=fontsize, loc="best")


def save_atomically(fig, path):
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=110)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; the PNG is an ordinary result file
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    finally:
        plt.close(fig)


def backbone_figure(bb, path):
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8, 4), sharey=True)
    ax1.plot(bb["frequency_rad_s"], bb["amplitude"], "C0", lw=1.8)
    ax1.set_xlabel(r"frequency $\omega$ [rad/s]")
    ax1.set_ylabel("amplitude")
    ax1.set_title("Backbone")
    ax1.grid(alpha=0.3)
    ax2.plot([100 * z for z in bb["damping"]], bb["amplitude"], "C1", lw=1.8)
    ax2.set_xlabel(r"damping ratio $\zeta$ [%]")
    ax2.set_title("Amplitude-dependent damping")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    save_atomically(fig, path)


def runs_by_stability(omega, amp, stable):
    """Consecutive runs of equal stability; neighbouring runs share their boundary point so the curve is unbroken."""
    runs, start = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            end = min(i + 1, len(stable))
            runs.append((stable[start], omega[start:end], amp[start:end]))
            start = i
    return runs


def frc_figure(frc, bb, val, path):
    fig, ax = plt.subplots(figsize=(7, 4.8))
    branches = {}
    for w, a, s, b in zip(frc["omega_rad_s"], frc["amplitude"], frc["stable"], frc["branch"]):
        branches.setdefault(int(b), ([], [], []))
        branches[int(b)][0].append(w)
        branches[int(b)][1].append(a)
        branches[int(b)][2].append(s)
    labelled = set()
    for b in sorted(branches):
        omega, amp, stable = branches[b]
        for s, w, a in runs_by_stability(omega, amp, stable):
            label = ("SSM ROM, stable" if s else "SSM ROM, unstable") if s not in labelled else None
            labelled.add(s)
            ax.plot(w, a, "-" if s else "--", color="C0" if s else "C3", lw=1.8 if s else 1.4, label=label)
    if bb is not None:
        lo, hi = min(frc["omega_rad_s"]), max(frc["omega_rad_s"])
        pts = [(w, a) for w, a in zip(bb["frequency_rad_s"], bb["amplitude"]) if lo <= w <= hi]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], color="0.55", lw=1.0, ls=":", label="backbone")
    if val is not None:
        ok = [(w, a) for w, a in zip(val["omega_rad_s"], val["amplitude_full"]) if math.isfinite(a)]
        ax.plot([p[0] for p in ok], [p[1] for p in ok], "ko", ms=5, mfc="none", mew=1.3, label="full model")
    finish_amplitude_axes(ax, r"forcing frequency $\Omega$ [rad/s]", "Forced response", fontsize=8)
    fig.tight_layout()
    save_atomically(fig, path)


def header_of(path):
    with open(path, newline="") as f:
        for r in csv.reader(f):
            if r:
                return [h.strip() for h in r]
    return []


def output_columns(header):
    """The per-output columns of a 2m-D SSM's CSV: after `branch`, before the first w_abs_mode column."""
    if "branch" not in header:
        return []
    cols = []
    for h in header[header.index("branch") + 1:]:
        if h.startswith("w_abs_mode"):
            break
        cols.append(h)
    return cols


def families(out):
    """Backbone branch -> family name from results.json (None when absent)."""
    try:
        import json
        with open(os.path.join(out, "results.json")) as f:
            res = json.load(f)
        return {int(p["branch"]): p.get("family", "") for p in res.get("backbone", [])}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def by_branch(data, xs, ys, extra=None):
    branches = {}
    for i, b in enumerate(data["branch"]):
        e = branches.setdefault(int(b), ([], [], []))
        e[0].append(data[xs][i])
        e[1].append(data[ys][i])
        e[2].append(data[extra][i] if extra else True)
    return branches


def plot_branches_by_stability(ax, data, xs, ys):
    """Each branch of (data[xs], data[ys]) in its own colour, solid where stable and dashed where not;
    "stable" and "unstable" labelled once each."""
    labelled = set()
    branches = by_branch(data, xs, ys, "stable")
    for b in sorted(branches):
        x, y, stable = branches[b]
        for st, u, v in runs_by_stability(x, y, stable):
            label = ("stable" if st else "unstable") if st not in labelled else None
            labelled.add(st)
            ax.plot(u, v, "-" if st else "--", color="C%d" % (b % 10), lw=1.6 if st else 1.2, label=label)


def multimode_backbone_figure(bb, outputs, names, path):
    n = len(outputs)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4), squeeze=False)
    for ax, col in zip(axes[0], outputs):
        for k, b in enumerate(sorted(by_branch(bb, "frequency_rad_s", col))):
            w, a, _ = by_branch(bb, "frequency_rad_s", col)[b]
            ax.plot(w, a, color="C%d" % (k % 10), lw=1.6, label=names.get(b) or "branch %d" % b)
        finish_amplitude_axes(ax, r"frequency $\Omega$ [rad/s]", "Backbones: " + col)
    fig.tight_layout()
    save_atomically(fig, path)


def multimode_frc_figure(frc, outputs, bif, val, path):
    n = len(outputs)
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.4), squeeze=False)
    marker = {0: ("s", "fold"), 1: ("*", "Hopf"), 2: ("D", "branch point")}
    for p, (ax, col) in enumerate(zip(axes[0], outputs)):
        plot_branches_by_stability(ax, frc, "omega_rad_s", col)
        if p == 0 and bif is not None and bif["order"]:
            top = max(bif["order"])
            shown = set()
            for o, t, w, a in zip(bif["order"], bif["type"], bif["omega_rad_s"], bif["amplitude"]):
                if o != top:
                    continue
                m, name = marker.get(int(t), ("o", "bifurcation"))
                ax.plot([w], [a], m, color="k", ms=7, mfc="none", label=name if name not in shown else None)
                shown.add(name)
        if p == 0 and val is not None:
            ok = [(w, a) for w, a in zip(val["omega_rad_s"], val["amplitude_full"]) if math.isfinite(a)]
            ax.plot([q[0] for q in ok], [q[1] for q in ok], "ko", ms=5, label="full model")
        finish_amplitude_axes(ax, r"forcing frequency $\Omega$ [rad/s]", "Forced response: " + col)
    fig.tight_layout()
    save_atomically(fig, path)


def main_multimode(out, paths):
    """The 2m-D SSM's plots; False when the CSV files are the 2-D ones."""
    frc_path, bb_path = paths["frc"], paths["backbone"]
    multimode = any(os.path.exists(q) and any(h.startswith("w_abs_mode") for h in header_of(q)) for q in (frc_path, bb_path))
    if not multimode:
        return False
    if os.path.exists(bb_path):
        outputs = output_columns(header_of(bb_path))
        bb = read_csv(bb_path, ["frequency_rad_s", "branch"] + outputs)
        multimode_backbone_figure(bb, outputs, families(out), os.path.join(out, "backbone.png"))
    if os.path.exists(frc_path):
        outputs = output_columns(header_of(frc_path))
        frc = read_csv(frc_path, ["omega_rad_s", "stable", "branch"] + outputs)
        if not frc["omega_rad_s"]:
            raise InputError("%s: no rows" % frc_path)
        bif_path = os.path.join(out, "bifurcations.csv")
        bif = read_csv(bif_path, ["order", "type", "omega_rad_s", "amplitude"]) if os.path.exists(bif_path) else None
        val = read_csv(paths["validation"], ["omega_rad_s", "amplitude_full"]) if os.path.exists(paths["validation"]) else None
        multimode_frc_figure(frc, outputs, bif, val, os.path.join(out, "frc.png"))
    return True


def amplitude_curve_figures(out):
    """amplitude_curve_K.png per amplitude_curve_K.csv: the highest order's branches, solid stable, dashed unstable."""
    written = []
    for name in sorted(os.listdir(out)):
        if not (name.startswith("amplitude_curve_") and name.endswith(".csv")):
            continue
        path = os.path.join(out, name)
        data = read_csv(path, ["order", "omega_rad_s", "eps", "amplitude", "stable", "branch"])
        if not data["order"]:
            raise InputError("%s: no rows" % path)
        top = max(data["order"])
        keep = [i for i, o in enumerate(data["order"]) if o == top]
        data = {k: [v[i] for i in keep] for k, v in data.items()}
        fig, ax = plt.subplots(figsize=(5.2, 4.2))
        plot_branches_by_stability(ax, data, "eps", "amplitude")
        title = r"Response at $\Omega$ = %.6g rad/s (order %d)" % (data["omega_rad_s"][0], int(top))
        finish_amplitude_axes(ax, r"forcing amplitude $\varepsilon$", title)
        fig.tight_layout()
        png = os.path.join(out, name[:-4] + ".png")
        save_atomically(fig, png)
        written.append(png)
    return written


def main(argv):
    if len(argv) != 2 or argv[1].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    out = argv[1]
    paths = {name: os.path.join(out, name + ".csv") for name in ("backbone", "frc", "validation")}
    try:
        if not os.path.exists(paths["backbone"]) and not os.path.exists(paths["frc"]):
            raise InputError("%s: neither backbone.csv nor frc.csv is there" % out)
        amplitude_curve_figures(out)
        if main_multimode(out, paths):
            return 0
        bb = None
        if os.path.exists(paths["backbone"]):
            bb = read_csv(paths["backbone"], ["amplitude", "frequency_rad_s", "damping"])
            backbone_figure(bb, os.path.join(out, "backbone.png"))
        if os.path.exists(paths["frc"]):
            frc = read_csv(paths["frc"], ["omega_rad_s", "amplitude", "stable", "branch"])
            if not frc["omega_rad_s"]:
                raise InputError("%s: no rows" % paths["frc"])
            val = None
            if os.path.exists(paths["validation"]):
                val = read_csv(paths["validation"], ["omega_rad_s", "amplitude_rom", "amplitude_full"])
            frc_figure(frc, bb, val, os.path.join(out, "frc.png"))
    except (InputError, OSError) as e:
        print("plot_ssm.py: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

#!/usr/bin/env python3
"""Plots of `ssmkit ssm` results: backbone and forced response curve (FRC) of a 2-D SSM.

    python3 scripts/plot_ssm.py OUTDIR

Reads from OUTDIR (CSV with a header line; the order of the columns does not matter):
    backbone.csv    amplitude,frequency_rad_s,damping          -> backbone.png (frequency and damping vs amplitude)
    frc.csv         omega_rad_s,amplitude,stable,branch        -> frc.png (solid stable, dashed unstable, each branch
                                                                  drawn separately; the backbone overlaid if present)
    validation.csv  omega_rad_s,amplitude_rom,amplitude_full   -> full-model points as markers on frc.png (optional)
`stable` is 1/0 or true/false; `branch` is an integer id, points of a branch in curve order.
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
    ax.set_xlabel(r"forcing frequency $\Omega$ [rad/s]")
    ax.set_ylabel("amplitude")
    ax.set_title("Forced response")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    save_atomically(fig, path)


def main(argv):
    if len(argv) != 2 or argv[1].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    out = argv[1]
    paths = {name: os.path.join(out, name + ".csv") for name in ("backbone", "frc", "validation")}
    try:
        if not os.path.exists(paths["backbone"]) and not os.path.exists(paths["frc"]):
            raise InputError("%s: neither backbone.csv nor frc.csv is there" % out)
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

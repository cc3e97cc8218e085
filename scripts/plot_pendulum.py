#!/usr/bin/env python3
"""Plots of `ssmkit pendulum` / `ssmkit pendulum-robustness` results, like the paper's figures.

    python3 scripts/plot_pendulum.py DIR               # tracking.png, start_minus180.png, ssm_phase_plane.png
    python3 scripts/plot_pendulum.py --robustness DIR  # robustness.png
    python3 scripts/plot_pendulum.py --wait DIR        # as the first, once DIR/.csv_ready exists
                                                       # (started early so the import overlaps the run)

Reads the CSV files the command wrote into DIR (angles in deg, thetadot in rad/s, u in N m).
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:  # exit code 3: this interpreter has no matplotlib (the caller tries another)
    print("plot_pendulum.py: matplotlib is not available for " + sys.executable, file=sys.stderr)
    sys.exit(3)


def save_atomically(fig, path):
    """The PNG goes to a temporary file in the same folder, then is renamed over path: an
    interrupted run never leaves a truncated picture (the C++ side does the same for its files)."""
    folder, name = os.path.split(path)
    temporary = os.path.join(folder, ".%s.tmp-%d.png" % (name, os.getpid()))
    try:
        fig.savefig(temporary, dpi=110)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    return {name: [float(r[i]) for r in data] for i, name in enumerate(header)}


def tracking_figure(data, title, path):
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax1.plot(data["t"], data["theta_ref"], "k--", lw=1.2, label=r"$\theta^\star$")
    ax1.plot(data["t"], data["theta_fom"], "C0", lw=1.5, label="FOM (CVODE)")
    ax1.plot(data["t"], data["theta_rom"], "C1:", lw=1.5, label="ROM (SSM)")
    ax1.axvline(4.0, color="0.6", lw=0.8)
    ax1.set_ylabel(r"$\theta$ [deg]")
    ax1.set_title(title)
    ax1.legend(loc="lower right", fontsize=8)
    ax2.plot(data["t"], data["thetadot_ref"], "k--", lw=1.2, label=r"$\dot\theta^\star$")
    ax2.plot(data["t"], data["thetadot_fom"], "C0", lw=1.5, label="FOM")
    ax2.plot(data["t"], data["thetadot_rom"], "C1:", lw=1.5, label="ROM")
    ax2.axvline(4.0, color="0.6", lw=0.8)
    ax2.set_ylabel(r"$\dot\theta$ [rad/s]")
    ax2.set_xlabel("t [s]")
    ax2.set_ylim(-6, 6)
    fig.tight_layout()
    save_atomically(fig, path)
    plt.close(fig)


def phase_plane_figure(ssm, track, path):
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(ssm["theta_autonomous"], ssm["thetadot_autonomous"], "g", lw=2.5, label="SSM W0 (autonomous)")
    for name, style in (("phi0", "C2--"), ("phi90", "C3--"), ("phi180", "C4--"), ("phi270", "C5--")):
        if "theta_" + name in ssm:
            ax.plot(ssm["theta_" + name], ssm["thetadot_" + name], style, lw=1, label="W(p, %s deg; D)" % name[3:])
    ax.plot(track["theta_fom"], track["thetadot_fom"], "C0", lw=1, label=r"FOM from $-180$ deg")
    ax.plot(track["theta_ref"], track["thetadot_ref"], "k:", lw=1, label="reference")
    ax.set_xlabel(r"$\theta$ [deg]")
    ax.set_ylabel(r"$\dot\theta$ [rad/s]")
    ax.set_ylim(-8, 8)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Slow SSM of the pendulum and the controlled orbit")
    fig.tight_layout()
    save_atomically(fig, path)
    plt.close(fig)


def robustness_figure(data, path):
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    groups = {}
    for b, q, m, a, e in zip(data["damping"], data["spectral_quotient"], data["eps_order"], data["amplitude"],
                             data["max_error_deg"]):
        if e == e:  # skip NaN (no periodic orbit found or the full model escaped)
            groups.setdefault((b, q, int(m)), []).append((a, e))
    colours = {}
    for (b, q, m), points in sorted(groups.items()):
        points.sort()
        colour = colours.setdefault((b, q), "C%d" % len(colours))
        ax.loglog([p[0] for p in points], [max(p[1], 1e-9) for p in points], "o-" if m == 1 else "s--", ms=3,
                  color=colour, label="b = %g, Sigma = %d, eps^%d" % (b, q, m))
    ax.set_xlabel("forcing amplitude A of u = A sin(pi t) [N m]")
    ax.set_ylabel("max |theta_ROM - theta_FOM| on the orbit [deg]")
    ax.legend(fontsize=6, ncol=2)
    ax.set_title("ROM vs FOM error against forcing amplitude")
    fig.tight_layout()
    save_atomically(fig, path)
    plt.close(fig)


def wait_for(path, timeout_s=120.0):
    import time

    start = time.monotonic()
    while not os.path.exists(path):
        if time.monotonic() - start > timeout_s:
            print("plot_pendulum.py: gave up waiting for " + path, file=sys.stderr)
            sys.exit(4)
        time.sleep(0.01)
    os.remove(path)


def main(argv):
    if len(argv) == 3 and argv[1] == "--wait":
        # Started by ssmkit alongside its run: Ctrl-C is for ssmkit, which keeps its finished
        # files and ends this helper with SIGTERM (no Python traceback in the terminal).
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)
        wait_for(os.path.join(argv[2], ".csv_ready"))
        argv = [argv[0], argv[2]]
    if len(argv) == 3 and argv[1] == "--robustness":
        robustness_figure(read_csv(os.path.join(argv[2], "robustness.csv")), os.path.join(argv[2], "robustness.png"))
        return 0
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = argv[1]
    start0 = read_csv(os.path.join(out, "tracking_from_0.csv"))
    start180 = read_csv(os.path.join(out, "tracking_from_minus180.csv"))
    tracking_figure(start0, r"Tracking from $\theta_0 = 0$", os.path.join(out, "tracking.png"))
    tracking_figure(start180, r"Convergence from $\theta_0 = -180$ deg", os.path.join(out, "start_minus180.png"))
    phase_plane_figure(read_csv(os.path.join(out, "ssm_phase_plane.csv")), start180,
                       os.path.join(out, "ssm_phase_plane.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

"""What the Python tests share: the environment CTest gives them (tests/CMakeLists.txt:
python.test_*, one entry per file) and the comparison of results with the tool's results.json."""
import json
import math
import os
import re
import subprocess

import numpy as np
import scipy.io
import scipy.sparse as sp

SOURCE = os.environ["SSMKIT_SOURCE_DIR"]
OUTPUT = os.environ["SSMKIT_TEST_OUTPUT_DIR"]
CLI = os.environ["SSMKIT_CLI"]
BEAM = os.path.join(SOURCE, "data/configs/ssmtool-vonkarman-beam.yaml")
PLATE = os.path.join(SOURCE, "data/configs/ssmtool-vonkarman-plate.yaml")
PLATE_1TO1 = os.path.join(SOURCE, "data/configs/ssmtool-plate-1to1.yaml")
# Keys that measure this run (time, memory), not its mathematics: the rule of the tool's own
# before/after comparisons (a key's unit suffix says what it is; a ratio of times starts with time_ratio_).
VOLATILE = re.compile(r"(_s|seconds|wall_time_s|peak_rss_mb|memory_mb|_mb|overhead_ratio|_cpu_s)$|^time_ratio_")


def volatile(key):
    return VOLATILE.search(key) is not None


def compare(a, b, path="results"):
    """Structure exact; numbers equal to 1e-9 of their scale: two processes differ by rounding only
    (their heaps differ, so the order of some reductions does: measured ~1e-13)."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        keys_a = {k for k in a if not volatile(k)}
        keys_b = {k for k in b if not volatile(k)}
        assert keys_a == keys_b, f"{path}: keys differ: {sorted(keys_a ^ keys_b)}"
        for k in keys_a:
            compare(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{path}: lengths {len(a)} vs {len(b) if isinstance(b, list) else b}"
        scale = max((abs(x) for x in a if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)), default=1.0)
        for i, (x, y) in enumerate(zip(a, b)):
            if isinstance(x, (int, float)) and not isinstance(x, bool) and isinstance(y, (int, float)):
                assert x == y or abs(x - y) <= 1e-9 * max(scale, abs(x)), f"{path}[{i}]: {x} vs {y}"
            else:
                compare(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, (int, float)):
        assert a == b or abs(a - b) <= 1e-9 * max(abs(a), abs(b)), f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"



def run_cli(command, config, out, sets=()):
    """`ssmkit COMMAND CONFIG --set ...` into `out`; its results.json."""
    subprocess.run([CLI, command, config, "--out", out, "--no-plots"] + [a for s in sets for a in ("--set", s)], check=True,
                   capture_output=True)
    with open(os.path.join(out, "results.json")) as f:
        return json.load(f)


def rows(table, keys, order=None):
    """A table's rows (of one order) as results.json lists them: dicts of Python numbers and lists."""
    n = len(table[keys[0]])
    picked = range(n) if order is None else np.flatnonzero(np.asarray(table["order"]) == order)
    out = []
    for i in picked:
        row = {}
        for k in keys:
            v = table[k][i]
            row[k] = v.tolist() if isinstance(v, (np.ndarray, np.generic)) else v
        out.append(row)
    return out


def complex_list(values):
    """results.json's complex numbers ({re, im}) as a numpy array."""
    return np.array([complex(v["re"], v["im"]) for v in values])


def write_chain(folder, n, force):
    """The chain of tests/plugins/chain_force.c as a user's model: unit masses and springs (the first
    grounded), `force` the config's force entry; returns the config's path."""
    os.makedirs(folder, exist_ok=True)
    K = sp.diags([2.0 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, -1, 1], format="coo")
    K = sp.lil_matrix(K)
    K[n - 1, n - 1] = 1.0
    scipy.io.mmwrite(os.path.join(folder, "K.mtx"), sp.coo_matrix(K), symmetry="symmetric")
    scipy.io.mmwrite(os.path.join(folder, "M.mtx"), sp.identity(n, format="coo"), symmetry="symmetric")
    config = os.path.join(folder, "chain.yaml")
    with open(config, "w") as f:
        f.write("model:\n  mass: M.mtx\n  stiffness: K.mtx\n  damping: {type: rayleigh, alpha: 0.0, beta: 0.02}\n"
                f"  loads:\n    - {{name: tip, dof: {n}}}\n  outputs:\n    - {{name: tip_x, dof: {n}}}\n  force: {force}\n"
                "  amplitude_scale: 0.1\n")
    return config


def chain_force(x, k2=40.0, k3=900.0):
    """chain_force.c in numpy: g(d) = k2 d^2 + k3 d^3 on each stretch d_i = x_i - x_{i-1} (x_{-1} = 0)."""
    d = np.diff(np.concatenate(([0.0], x)))
    g = k2 * d ** 2 + k3 * d ** 3
    f = g.copy()
    f[:-1] -= g[1:]
    return f


def chain_tensors(n, k2=40.0, k3=900.0):
    """chain_force's coefficient tensors in COO, (i, j, k, value) and (i, j, k, l, value): per spring
    d = x_b - x_a, d^2 = x_b^2 - 2 x_a x_b + x_a^2 and d^3 = x_b^3 - 3 x_a x_b^2 + 3 x_a^2 x_b - x_a^3 on
    row b and minus them on row a (a canonical entry (a, b) stands for both orders: -k2 there gives
    -2 k2 x_a x_b; (a, b, b) for three: -k3 gives -3 k3 x_a x_b^2)."""
    quadratic, cubic = [], []
    for b in range(n):
        a = b - 1
        for row, sign in ((b, 1.0), (a, -1.0)):
            if row < 0:
                continue
            quadratic.append((row, b, b, sign * k2))
            cubic.append((row, b, b, b, sign * k3))
            if a >= 0:
                quadratic += [(row, a, a, sign * k2), (row, a, b, -sign * k2)]
                cubic += [(row, a, b, b, -sign * k3), (row, a, a, b, sign * k3), (row, a, a, a, -sign * k3)]
    return np.array(quadratic), np.array(cubic)

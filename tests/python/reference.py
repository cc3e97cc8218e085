"""What the Python tests share: the environment CTest gives them (tests/CMakeLists.txt:
python.test_*, one entry per file) and the comparison of results with the tool's results.json."""
import json
import math
import os
import re
import subprocess

import numpy as np

SOURCE = os.environ["SSMKIT_SOURCE_DIR"]
OUTPUT = os.environ["SSMKIT_TEST_OUTPUT_DIR"]
CLI = os.environ["SSMKIT_CLI"]
BEAM = os.path.join(SOURCE, "data/configs/ssmtool-vonkarman-beam.yaml")
PLATE = os.path.join(SOURCE, "data/configs/ssmtool-vonkarman-plate.yaml")
PLATE_1TO1 = os.path.join(SOURCE, "data/configs/ssmtool-plate-1to1.yaml")
# Keys that measure this run (time, memory), not its mathematics: the rule of the tool's own
# before/after comparisons (a key's unit suffix says what it is).
VOLATILE = re.compile(r"(_s|seconds|wall_time_s|peak_rss_mb|memory_mb|_mb|overhead_ratio|_cpu_s)$")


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

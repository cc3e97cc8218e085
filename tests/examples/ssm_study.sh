#!/usr/bin/env bash
# examples/ssm_study.cpp (the study through the library, about 20 lines) against `ssmkit ssm` on
# the same config: every key the reduced-dynamics stage writes (backbones, forced responses and
# invariance residuals of every order, the trusted domain, the output and normal-form
# coefficients) must be equal, value for value: one implementation behind both.
#   bash tests/examples/ssm_study.sh EXAMPLE CLI WORKDIR
set -euo pipefail
example=$1
cli=$2
work=$3
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
config=$root/data/configs/ssmtool-vonkarman-beam.yaml
rm -rf "$work" && mkdir -p "$work"
"$example" "$config" > "$work/example.json" 2> "$work/example.log"
grep -q "backbone: amplitude" "$work/example.log"
"$cli" ssm "$config" --no-plots --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false \
  --out "$work/cli" 2> "$work/cli.log"
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
example = json.load(open(f"{work}/example.json"))
cli = json.load(open(f"{work}/cli/results.json"))
# The two processes run the same code on the same model; they differ only by rounding (their heaps
# differ, and with them the alignment that decides Eigen's vectorised summation order): measured
# 8e-14 relative on the backbones, 1e-15 on the forced responses. Structure (keys, lengths, branch
# numbers, stability flags) must be equal; each number within 1e-9 of the largest magnitude under
# its key (the SSM's solves are checked to a backward error of 1e-10; sqrt(cond K) ~ 1e3 here).
def floats(x):
    if isinstance(x, dict): return [f for v in x.values() for f in floats(v)]
    if isinstance(x, list): return [f for v in x for f in floats(v)]
    return [abs(x)] if isinstance(x, float) else []
def same(a, b, scale, path):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a: same(a[k], b[k], scale, f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), (path, len(a), len(b))
        for i, (x, y) in enumerate(zip(a, b)): same(x, y, scale, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert abs(a - b) <= 1e-9 * scale, (path, a, b)
    else:
        assert a == b, (path, a, b)
keys = ["backbone", "backbone_by_order", "frc", "frc_by_order", "invariance_residual", "rho_trusted",
        "rho_convergence_estimate", "output_coefficients", "normal_form_gamma"]
for k in keys:
    assert k in example and k in cli, k
    same(example[k], cli[k], max(floats(cli[k]) + [1e-300]), k)
assert len(example["frc"]) > 100 and len(example["backbone"]) == 60, (len(example["frc"]), len(example["backbone"]))
assert set(example["frc_by_order"]) == {"3", "5", "7"}
print("example and CLI agree on", ", ".join(keys))
PY

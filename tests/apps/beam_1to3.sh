#!/usr/bin/env bash
# End-to-end: SSMTool's 1:3 beam (data/configs/ssmtool-beam-1to3.yaml: clamped-pinned von Kármán
# beam with a midspan support spring). `ssmkit modes`: w_2 / w_1 = 3.0006 with the spring and
# 3.2406 without (exact Euler-Bernoulli; 100 Hermite elements are within 4e-8 of it,
# tests/fem/beam_springs_test.cpp); `ssmkit ssm` over modes 1 and 2 reports their 1:3 inner
# resonance in results.json. Bad spring input is an error naming the key.
#   bash tests/apps/beam_1to3.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
config="$root/data/configs/ssmtool-beam-1to3.yaml"
"$cli" modes "$config" --count 3 --out "$work/modes" > "$work/modes.txt"
"$cli" modes "$config" --count 3 --set 'springs=[]' --out "$work/modes-free" > "$work/modes-free.txt"
# The SSM to order 3 (the lowest order at which 3 lambda_1 ~ lambda_2 enters), no forcing, no
# full-model runs: only the spectrum, the SSM and the reduced dynamics' resonance report.
"$cli" ssm "$config" --set 'ssm.orders=[3]' --set ssm.forcing=null --set ssm.validation.frequencies=0 \
  --set ssm.validation.free_decay=false --out "$work/ssm" 2> "$work/ssm.log"
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
# The issue's Euler-Bernoulli ratios are given to 5 digits (rounding 5e-5), far above the mesh's error.
for folder, ratio in (("modes", 3.0006), ("modes-free", 3.2406)):
    r = json.load(open(f"{work}/{folder}/results.json"))
    assert r["dof"] == 298, r["dof"]
    w = r["natural_frequencies_rad_s"]
    assert abs(w[1] / w[0] - ratio) < 5e-5, (folder, w[:2], w[1] / w[0])
ssm = json.load(open(f"{work}/ssm/results.json"))
assert sorted({m["mode"] for m in ssm["master_modes"]}) == [1, 2], ssm["master_modes"]  # both pairs
ir = ssm["inner_resonances"]
assert len(ir) == 1 and ir[0]["modes"] == [1, 2] and ir[0]["ratio"] == "1:3", ir
# the detuning of 3 w_1 from w_2: 2.0e-4 on this tuned spring
w = ssm["natural_frequencies_rad_s"]
assert abs(ir[0]["detuning"] - abs(w[1] / (3 * w[0]) - 1)) < 1e-5, (ir, w[:2])
print("1:3 beam end-to-end OK")
PY
grep -q "inner resonance 1:3 between modes 1 and 2" "$work/ssm.log"
# bad input: a spring off the beam names its key, value and the beam's length
if "$cli" modes "$config" --set 'springs=[{x: 3.0, direction: w, stiffness: 37}]' --out "$work/bad" 2> "$work/bad.txt"; then
  echo "expected failure for a spring off the beam"; exit 1
fi
grep -q "springs\[0\].x = 3: need a position on the beam, 0 <= x <= geometry.length = 2.7 m" "$work/bad.txt"

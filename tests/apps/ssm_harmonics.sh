#!/usr/bin/env bash
# End-to-end: multi-harmonic loads and base excitation of `ssmkit ssm` (ssm.forcing.harmonics, .loads, .type: base,
# .base, .output_harmonics; apps/ssmkit/ssm_config.hpp). Bad values are errors naming the key before any computation;
# on a 4-element beam `harmonics: [{k: 1, cos: 1}]` writes the FRC of `harmonic: 1` (the same load, the same numbers);
# a two-harmonic load reports its harmonics per output and the kept O(eps) terms; a base excitation is the study of its
# inertial load, and absolute outputs are the relative ones plus the base's displacement.
#   bash tests/apps/ssm_harmonics.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
config="$root/data/configs/ssmtool-vonkarman-beam.yaml"
source "$root/tests/apps/ssm_fails.bash"  # fails EXPECTED_TEXT [--set ...]: the run of $config fails saying it
fails "ssm.forcing.harmonics[0].k = 0: an integer k >= 1" --set 'ssm.forcing.harmonics=[{k: 0, cos: 1}]' --set ssm.forcing.harmonic=null
fails "ssm.forcing.harmonics[1].k = 1: a harmonic not given before" \
  --set 'ssm.forcing.harmonics=[{k: 1, cos: 1}, {k: 1, sin: 1}]' --set ssm.forcing.harmonic=null
fails "ssm.forcing.harmonics" --set 'ssm.forcing.harmonics=[{k: 1, cos: 1}]'   # with harmonic: 1 too
fails "ssm.forcing.loads[0].harmonics[0].k = -1: an integer k >= 1" --set ssm.forcing.load=null --set ssm.forcing.harmonic=null \
  --set 'ssm.forcing.loads=[{load: body_force, harmonics: [{k: -1, cos: 1}]}]'
fails "ssm.forcing.loads[0].load = nothing" --set ssm.forcing.load=null --set ssm.forcing.harmonic=null \
  --set 'ssm.forcing.loads=[{load: nothing}]'
fails "ssm.forcing.type = shaker: need load" --set ssm.forcing.type=shaker
fails "ssm.forcing.base" --set 'ssm.forcing.base={direction: w, acceleration: 1}'
base=(--set ssm.forcing=null --set 'ssm.forcing={type: base, omega_range: [0.95, 1.05]}')
fails "ssm.forcing.base" "${base[@]}"
fails "ssm.forcing.base.direction = theta: a translation direction" "${base[@]}" --set 'ssm.forcing.base={direction: theta, acceleration: 1}'
fails "ssm.forcing.base.direction = v: unknown DOF direction" "${base[@]}" --set 'ssm.forcing.base={direction: v, acceleration: 1}'
fails "ssm.forcing.base.output = total: need relative" "${base[@]}" --set 'ssm.forcing.base={direction: w, acceleration: 1, output: total}'
fails "ssm.forcing.base.acceleration = 0" "${base[@]}" --set 'ssm.forcing.base={direction: w, acceleration: 0}'
test ! -e "$work/bad/results.json"  # refused before any computation

small=(--set mesh.elements=4 --set 'ssm.orders=[3,5]' --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false --no-plots)
range=(--set 'ssm.forcing.omega_range=[0.95,1.05]')
"$cli" ssm "$config" "${small[@]}" "${range[@]}" --out "$work/plain" 2> "$work/plain.log"
"$cli" ssm "$config" "${small[@]}" "${range[@]}" --set ssm.forcing.harmonic=null --set 'ssm.forcing.harmonics=[{k: 1, cos: 1}]' \
  --out "$work/listed" 2> "$work/listed.log"
cmp "$work/plain/frc.csv" "$work/listed/frc.csv"   # the same load: the same numbers, to the digit
"$cli" ssm "$config" "${small[@]}" "${range[@]}" --set ssm.forcing.harmonic=null \
  --set 'ssm.forcing.harmonics=[{k: 1, cos: 1}, {k: 3, cos: 0.5, sin: 0.5}]' --set ssm.forcing.output_harmonics=4 \
  --out "$work/two" 2> "$work/two.log"
grep -qF "O(eps) terms kept in the reduced dynamics" "$work/two.log"
"$cli" ssm "$config" "${small[@]}" "${base[@]}" --set 'ssm.forcing.base={direction: w, acceleration: 0.2}' --out "$work/relative" \
  2> "$work/relative.log"
"$cli" ssm "$config" "${small[@]}" "${base[@]}" --set 'ssm.forcing.base={direction: w, acceleration: 0.2, output: absolute}' \
  --out "$work/absolute" 2> "$work/absolute.log"
python3 - "$work" <<'PY'
import csv, json, math, sys
work = sys.argv[1]
two = json.load(open(f"{work}/two/results.json"))
f = two["forced_load"]
assert f["type"] == "load" and f["load_harmonics"] == [1, 3] and f["output_harmonics"] == 4, f
# 2-D, rotating frame: p^m e^{ik Omega t} is autonomous iff m1 - m2 + k = 1; k = 3 enters as conj(q)^2 e^{3i Omega t}.
assert all(t["exponents"][0] - t["exponents"][1] + t["harmonic"] == 1 for t in f["kept_in_reduced_dynamics"]), f
assert any(abs(t["harmonic"]) == 3 for t in f["kept_in_reduced_dynamics"]) and f["harmonics_in_w1_only"] == [], f
header = next(csv.reader(open(f"{work}/two/frc.csv")))
assert header[-5:] == [f"tip_w_h{k}" for k in range(5)], header
for p in two["frc"]:
    a = p["harmonic_amplitudes"][0]
    assert len(a) == 5 and abs(math.hypot(p["harmonics"][0][3]["re"], p["harmonics"][0][3]["im"]) - a[3]) <= 1e-15 * a[1], p
    # max |y| against its harmonics (triangle inequality; harmonics above 4 are below 1e-3 of it here)
    assert a[1] - sum(a[2:]) - a[0] <= p["amplitude"] * (1 + 1e-3) and p["amplitude"] <= sum(a) * (1 + 1e-3), p
rel, ab = (json.load(open(f"{work}/{k}/results.json")) for k in ("relative", "absolute"))
assert rel["forced_load"]["type"] == "base" and rel["forced_load"]["output"] == "relative", rel["forced_load"]
assert ab["forced_load"]["output"] == "absolute" and ab["forced_load"]["base"] == {"direction": "w", "acceleration": 0.2}, ab["forced_load"]
assert len(rel["frc"]) == len(ab["frc"]) > 0
for p, q in zip(rel["frc"], ab["frc"]):
    assert p["omega_rad_s"] == q["omega_rad_s"], (p, q)
    w = p["omega_rad_s"]
    d = -0.2 / w**2   # the base's displacement of a(t) = 0.2 cos(Omega t): H r = 1 at the tip's w
    shift = q["harmonics"][0][1]["re"] - p["harmonics"][0][1]["re"], q["harmonics"][0][1]["im"] - p["harmonics"][0][1]["im"]
    assert abs(shift[0] - d) <= 1e-12 * abs(d) and abs(shift[1]) <= 1e-12 * abs(d), (shift, d)
print("ssm harmonics and base excitation: ok")
PY

#!/usr/bin/env bash
# End-to-end: SSMTool's 1:3 beam (data/configs/ssmtool-beam-1to3.yaml: clamped-pinned von Kármán
# beam with a midspan support spring). `ssmkit modes`: w_2 / w_1 = 3.0006 with the spring and
# 3.2406 without (exact Euler-Bernoulli; 100 Hermite elements are within 4e-8 of it,
# tests/fem/beam_springs_test.cpp); `ssmkit ssm` over modes 1 and 2 reports their 1:3 inner
# resonance in results.json. Bad spring input is an error naming the key. On 20 elements (58 DOF,
# the same 1:3 tuning and Hopf points as 100) the full model past the Hopf point, started on the ROM's
# modulated response, keeps it: the envelope and its period as the ROM's (validation.past_hopf).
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
# Past the Hopf point: one forced steady state (the check runs only with one), no free decay.
"$cli" ssm "$config" --set mesh.elements=20 --set ssm.validation.frequencies=1 --set ssm.validation.free_decay=false \
  --no-plots --out "$work/hopf" 2> "$work/hopf.log" || { cat "$work/hopf.log" >&2; exit 1; }
python3 - "$work" <<'PY'
import json, math, sys
r = json.load(open(f"{sys.argv[1]}/hopf/results.json"))
top = max(b["order"] for b in r["bifurcations"])
hopf = sorted(b["omega_rad_s"] for b in r["bifurcations"] if b["order"] == top and b["type"] == "hopf" and b["branch"] == 0)
assert len(hopf) == 2, r["bifurcations"]  # SSMTool's two Hopf points (1.020 and 1.026 omega_1 at 100 elements)
h = r["validation"]["past_hopf"]
assert h["rom_cycle"] and h["integrator_success"], h
assert hopf[0] < h["omega_rad_s"] < hopf[1], (hopf, h["omega_rad_s"])  # midway between them, where the orbit is unstable
rom = (h["rom_amplitude_min"], h["rom_amplitude_max"])
# A modulated response: the ROM's envelope swings about its unstable periodic orbit's amplitude (measured: -30 % .. +27 %).
assert rom[0] < 0.9 * h["rom_fixed_point_amplitude"] < h["rom_fixed_point_amplitude"] < rom[1] / 1.1, (rom, h)
# The full model keeps it (after the start's transient: the last two of five cycles): the ROM at O(7) is within
# 0.16 % of the full model's periodic responses on this branch (the same run's forced steady states), and the
# envelope is sampled once a forcing period (31 a cycle: its extremes within (pi / 31)^2 / 2 of the swing, 0.1 % of
# its maximum): 1 % of the envelope's maximum and of the period hold those with room (measured: 0.32 %, 0.05 %, 0.14 %).
full = (h["amplitude_min"], h["amplitude_max"])
for a, b in zip(full, rom):
    assert abs(a - b) < 0.01 * rom[1], (full, rom)
assert abs(h["modulation_period_s"] / h["rom_modulation_period_s"] - 1) < 0.01, h
# Near the Hopf points the modulation's frequency is the critical pair's (rad/s, in physical time): within 10 % midway.
assert abs(2 * math.pi / h["rom_modulation_period_s"] / h["modulation_frequency_rad_s"] - 1) < 0.1, h
print(f"past the Hopf point: full-model envelope {full[0]:.6g} .. {full[1]:.6g}, ROM {rom[0]:.6g} .. {rom[1]:.6g}; "
      f"period {h['modulation_period_s']:.5g} s, ROM {h['rom_modulation_period_s']:.5g} s")
PY
# bad input: a spring off the beam names its key, value and the beam's length
if "$cli" modes "$config" --set 'springs=[{x: 3.0, direction: w, stiffness: 37}]' --out "$work/bad" 2> "$work/bad.txt"; then
  echo "expected failure for a spring off the beam"; exit 1
fi
grep -q "springs\[0\].x = 3: need a position on the beam, 0 <= x <= geometry.length = 2.7 m" "$work/bad.txt"

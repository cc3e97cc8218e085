#!/usr/bin/env bash
# End-to-end: `ssmkit modes` on the shipped SSMTool beam and plate; checks results.json against
# closed-form values (Euler-Bernoulli cantilever, Navier plate) and the VTU output.
#   bash tests/apps/modes.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
"$cli" modes "$root/data/configs/ssmtool-vonkarman-beam.yaml" --count 4 --out "$work/beam" > "$work/beam.txt"
"$cli" modes "$root/data/configs/ssmtool-vonkarman-plate.yaml" --count 3 --out "$work/plate" > "$work/plate.txt"
python3 - "$work" <<'PY'
import json, math, sys
work = sys.argv[1]
beam = json.load(open(f"{work}/beam/results.json"))
assert beam["dof"] == 30, beam["dof"]
ei, rho_a = 70e9 * 1e-9 / 12, 2700 * 1e-3
exact = 1.8751040687 ** 2 * math.sqrt(ei / rho_a)
w1 = beam["natural_frequencies_rad_s"][0]
# 10 Hermite elements: relative error ~1e-7 (tests/fem/beam_modes_test.cpp measures the O(h^4) rate)
assert abs(w1 - exact) / exact < 1e-6, (w1, exact)
# stiffness-proportional damping: zeta = beta w / 2, beta = kappa / E
zeta = beam["damping_ratios"][0]
assert abs(zeta - 1e7 / 70e9 * w1 / 2) < 1e-12, zeta
ev = beam["eigenvalues"][0]
assert abs(ev["re"] + zeta * w1) < 1e-9 and abs(ev["im"] - w1 * math.sqrt(1 - zeta * zeta)) < 1e-9, ev
assert len(beam["eigenvalues"]) == 8
for key in ("assembly_time_s", "eigen_time_s", "peak_rss_mb"):
    assert beam[key] > 0, key
plate = json.load(open(f"{work}/plate/results.json"))
assert plate["dof"] == 606, plate["dof"]
d = 70e9 * 0.01 ** 3 / (12 * (1 - 0.33 ** 2))
navier = 2 * math.pi ** 2 * math.sqrt(d / (2700 * 0.01))
# 10 x 10 mesh: within 1 % of the Navier value (tests/fem/plate_frequency_test.cpp measures convergence)
assert abs(plate["natural_frequencies_rad_s"][0] - navier) / navier < 0.01, (plate["natural_frequencies_rad_s"][0], navier)
# the shipped plate is SSMTool's own element: its first frequencies as SSMTool prints them (3
# decimals; tests/fem/yafec_shell_triangle_test.cpp checks five)
assert plate["element_variant"] == "yafec_trishell", plate["element_variant"]
for w, ssmtool in zip(plate["natural_frequencies_rad_s"], (306.689, 763.594, 767.750)):
    assert abs(w - ssmtool) <= 0.5e-3 + 1e-9 * ssmtool, (w, ssmtool)
vtu = open(f"{work}/plate/modes.vtu").read()
assert 'NumberOfPoints="121" NumberOfCells="200"' in vtu and 'Name="mode_3"' in vtu
print("modes end-to-end OK")
PY
# bad input: exit status 2 and a message naming the key
if "$cli" modes "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set mesh.elements=0 --out "$work/bad" 2> "$work/bad.txt"; then
  echo "expected failure for mesh.elements=0"; exit 1
fi
grep -q "mesh.elements = 0" "$work/bad.txt"

#!/usr/bin/env bash
# End-to-end: `ssmkit ssm` with ssm.forcing.superharmonic (apps/ssmkit/ssm_config.hpp) on the shipped
# data/configs/ssmtool-vonkarman-beam-superharmonic.yaml (SSMTool's 10-element beam near omega_1 / 3): bad input
# is an error naming the key; a run writes the response of harmonic 3 (superharmonic.csv), its peak hardened
# above omega_1 / 3 (by the eps^2 term q u conj(u)), and a converged full-model orbit at the peak
# (superharmonic_validation.csv, results.json validation.superharmonic_steady_states) whose error falls with the
# expansion's degree in the load (5 against 3) and is below the lower degree's error estimate.
#   bash tests/apps/ssm_superharmonic.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
config="$root/data/configs/ssmtool-vonkarman-beam-superharmonic.yaml"
source "$root/tests/apps/ssm_fails.bash"  # fails EXPECTED_TEXT [--set ...]: the run of $config fails saying it
fails "ssm.forcing.superharmonic.k" --set 'ssm.forcing.superharmonic={k: 1}'
fails "ssm.forcing.superharmonic.order_in_eps" --set 'ssm.forcing.superharmonic={k: 3, order_in_eps: 2}'
# The load as a list of harmonics (the key harmonic dropped): superharmonic takes a single cosine.
sed 's|^    harmonic: 1$|    harmonics: [{k: 1, cos: 1}]|' "$config" > "$work/listed.yaml"
grep -q "harmonics: \[{k: 1" "$work/listed.yaml"
config="$work/listed.yaml" fails "a single load (type load"
test ! -e "$work/bad/results.json"

# The shipped expansion (degree 5 in the load's phase variables) and the same at degree 3, each checked at its peak.
"$cli" ssm "$config" --no-plots --set ssm.validation.frequencies=1 --out "$work/e5" > "$work/e5.log" 2>&1 || { cat "$work/e5.log"; exit 1; }
"$cli" ssm "$config" --no-plots --set ssm.validation.frequencies=1 --set 'ssm.forcing.superharmonic={k: 3, order_in_eps: 3}' \
  --out "$work/e3" > "$work/e3.log" 2>&1 || { cat "$work/e3.log"; exit 1; }
python3 - "$work" <<'PY'
import csv, json, sys
work = sys.argv[1]
e5 = json.load(open(f"{work}/e5/results.json"))
e3 = json.load(open(f"{work}/e3/results.json"))
s5, s3 = e5["superharmonic"], e3["superharmonic"]
assert s5["k"] == 3 and s5["order_in_eps"] == 5 and s3["order_in_eps"] == 3, (s5["k"], s5["order_in_eps"], s3["order_in_eps"])
w1 = e5["natural_frequencies_rad_s"][0]
rows = list(csv.DictReader(open(f"{work}/e5/superharmonic.csv")))
assert len(rows) == len(s5["points"]) > 20, len(rows)
h3 = [float(r["harmonic_3"]) for r in rows]
top = max(range(len(h3)), key=h3.__getitem__)
# The CSV's largest harmonic is the reported peak (to the continuation's sampling), inside the range, above omega_1 / 3.
assert 0 < top < len(h3) - 1, top
assert abs(h3[top] - s5["peak_harmonic"]) <= 0.02 * s5["peak_harmonic"], (h3[top], s5["peak_harmonic"])
assert s5["peak_omega_rad_s"] > w1 / 3 * 1.001, (s5["peak_omega_rad_s"], w1 / 3)  # hardened by > 0.1 % (~0.2 % expected)
err = {}
for name, run in (("e5", e5), ("e3", e3)):
    check = run["validation"]["superharmonic_steady_states"]
    assert len(check) == 1, check
    c = check[0]
    assert c["converged"] and c["periodicity_defect"] < 1e-7, c
    table = list(csv.DictReader(open(f"{work}/{name}/superharmonic_validation.csv")))
    assert abs(float(table[0]["harmonic_full"]) - c["harmonic_full"]) <= 1e-9 * c["harmonic_full"], (table[0], c)
    err[name] = abs(c["harmonic_rom"] - c["harmonic_full"])
# At the peak the error falls with the degree in the load (eps^4 terms move the peak: 0.6 % of its height at degree 3,
# 1e-4 at 5 when this test was written), and the degree-5 model's error is below its difference from the degree-3
# model (the lower model's error estimate).
assert err["e5"] < err["e3"], err
assert err["e5"] < abs(s3["peak_harmonic"] - s5["peak_harmonic"]), (err, s3["peak_harmonic"], s5["peak_harmonic"])
print(f"superharmonic 1:3: peak {s5['peak_harmonic']:.6e} at {s5['peak_omega_rad_s']:.6f} rad/s (omega/3 = {w1/3:.6f}); "
      f"error against the full model {err['e5']:.2e} (eps^5), {err['e3']:.2e} (eps^3)")
PY

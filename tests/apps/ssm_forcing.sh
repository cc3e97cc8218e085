#!/usr/bin/env bash
# End-to-end: the `ssm.forcing.nonautonomous_order` and `ssm.validation.method` keys of `ssmkit ssm`
# (apps/ssmkit/ssm_config.hpp). Bad values are errors naming the key, the value and the range, before
# any computation; on a 4-element beam the default is order - 1 at each reported order, its cost is
# (K + 1)(K + 2)/2 factorisations per Omega sample (a 2-D SSM, one load harmonic), the forced response is
# continued with its folds located, and nonautonomous_order 0 is the polar level-set sweep.
#   bash tests/apps/ssm_forcing.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
config="$root/data/configs/ssmtool-vonkarman-beam.yaml"
source "$root/tests/apps/ssm_fails.bash"  # fails EXPECTED_TEXT [--set ...]: the run of $config fails saying it
range="an integer 0..6 (below the highest of ssm.orders, 7; omit it for order - 1 at each order)"
fails "ssm.forcing.nonautonomous_order = -1: $range" --set ssm.forcing.nonautonomous_order=-1
fails "ssm.forcing.nonautonomous_order = 7: $range" --set ssm.forcing.nonautonomous_order=7
fails "ssm.forcing.nonautonomous_order = 2.5: $range" --set ssm.forcing.nonautonomous_order=2.5
fails "ssm.forcing.nonautonomous_order = two: $range" --set ssm.forcing.nonautonomous_order=two
fails "ssm.forcing.nonautonomous_order = 3: an integer 0..2 (below the highest of ssm.orders, 3;" \
  --set 'ssm.orders=[3]' --set ssm.forcing.nonautonomous_order=3
fails "ssm.validation.method = fast: need auto, shooting or periods" --set ssm.validation.method=fast
fails "ssm.nearby_shift_iterations = -1: 0 (factorise every shift) .. 500" --set ssm.nearby_shift_iterations=-1
fails "ssm.nearby_held_factors = 0: 1..64 anchor factors a lane" --set ssm.nearby_held_factors=0
fails "ssm.forcing.nodes = 1: 2..64 Chebyshev nodes of omega_range" --set ssm.forcing.nodes=1
test ! -e "$work/bad/results.json"  # refused before any computation

small=(--set mesh.elements=4 --set 'ssm.orders=[3,5]' --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false --no-plots)
"$cli" ssm "$config" "${small[@]}" --out "$work/default" 2> "$work/default.log"
"$cli" ssm "$config" "${small[@]}" --set ssm.forcing.nonautonomous_order=0 --out "$work/k0" 2> "$work/k0.log"
"$cli" ssm "$config" "${small[@]}" --set ssm.forcing.nonautonomous_order=1 --out "$work/k1" 2> "$work/k1.log"
# With ssm.nearby_shift_iterations > 0, from 10^4 DOF (MechanicalSsmOptions.nearby_shift_min_size), the O(eps)
# part solves nearby shifts by GMRES, all Omega nodes in one recursion; the default factorises every shift.
large=(--set mesh.elements=3334 --set 'ssm.orders=[5]' --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false --no-plots)
"$cli" ssm "$config" "${large[@]}" --set ssm.nearby_shift_iterations=30 --out "$work/nearby" 2> "$work/nearby.log"
"$cli" ssm "$config" "${large[@]}" --out "$work/direct" 2> "$work/direct.log"
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
d = json.load(open(f"{work}/default/results.json"))
f = d["forced_part"]
assert f["nonautonomous_order_by_order"] == {"3": 2, "5": 4} and f["nonautonomous_order"] == 4, f
assert f["method"] == "continuation in Omega of the rotated model", f
# One model at the top order: (K + 1)(K + 2)/2 = 15 shifts Lambda_m + i Omega per Omega sample, one factorisation each.
assert f["omega_samples"] == 7 and f["factorizations"] == 7 * 15, f
assert f["per_omega_sample_s"] > 0 and f["per_sweep_s"] >= f["seconds"] > 0 and f["time_ratio_to_autonomous_ssm"] > 0, f
# The hardening peak's folds, per order, inside the range. Stability changes only at a located bifurcation (a fold or
# branch point: a real eigenvalue through 0; a Hopf point: a pair through the axis), and on the branch from the
# linear response (branch 0: stable, a saddle between its saddle-node folds, stable again) at every one of them; a
# fold of a seeded branch may join a saddle to a source, both unstable.
for o in (3, 5):
    frc, bif = d["frc_by_order"][str(o)], [b for b in d["bifurcations"] if b["order"] == o]
    om = [p["omega_rad_s"] for p in frc]
    folds = [b["omega_rad_s"] for b in bif if b["type"] == "fold"]
    assert len(folds) >= 2 and all(min(om) < f < max(om) for f in folds), (o, folds)
    for branch in {p["branch"] for p in frc}:
        flags = [p["stable"] for p in frc if p["branch"] == branch]
        changes = sum(a != b for a, b in zip(flags, flags[1:]))
        located = sum(b["branch"] == branch for b in bif)
        assert changes <= located and (branch != 0 or changes == located), (o, branch, changes, bif)
k0 = json.load(open(f"{work}/k0/results.json"))
assert k0["forced_part"]["method"] == "level set of the p^0 polar normal form", k0["forced_part"]
assert k0["forced_part"]["nonautonomous_order_by_order"] == {"3": 0, "5": 0}, k0["forced_part"]
assert "bifurcations" not in k0
k1 = json.load(open(f"{work}/k1/results.json"))
assert k1["forced_part"]["nonautonomous_order_by_order"] == {"3": 1, "5": 1} and k1["forced_part"]["factorizations"] == 7 * 3, k1["forced_part"]
# Nearby shifts: each shift factorised or solved by GMRES (at least once: two lanes may both make an anchor); the
# ablation factorises each once. The same response to the solve tolerance: the folds' frequencies to 1e-9 relative
# (the coefficients agree to ~1e-12, the solves' backward error times their conditioning).
near, direct = (json.load(open(f"{work}/{k}/results.json")) for k in ("nearby", "direct"))
n, g = near["forced_part"], direct["forced_part"]
assert n["factorizations"] + n["nearby_solves"] >= 7 * 15 and n["nearby_iterations"] >= n["nearby_solves"] > 0, n
assert g["factorizations"] == 7 * 15 and g["nearby_solves"] == 0 == g["nearby_iterations"], g
folds = lambda r: sorted(b["omega_rad_s"] for b in r.get("bifurcations", []) if b["type"] == "fold")
assert len(folds(near)) == len(folds(direct)), (folds(near), folds(direct))
assert all(abs(a - b) <= 1e-9 * b for a, b in zip(folds(near), folds(direct))), (folds(near), folds(direct))
peak = lambda r: max(p["amplitude"] for p in r["frc"])
assert abs(peak(near) - peak(direct)) <= 1e-9 * peak(direct), (peak(near), peak(direct))
print("ssm forcing keys: ok")
PY

#!/usr/bin/env bash
# End-to-end: `ssmkit ssm` with ssm.forcing.type = parametric (apps/ssmkit/ssm_config.hpp) on the shipped
# data/configs/vonkarman-beam-parametric.yaml at 4 elements: bad input (a matrix of the wrong size or not
# symmetric, a DOF out of range, a range not around 2 omega, two sources of K_p) is an error naming the key and
# what is expected; a run gives the tongue, which is the closed form at leading order (exact with C = beta K),
# the branches with the tongue's boundaries as the trivial branch's branch points, the trivial orbit's growth
# inside and decay outside on the full model, and shooting orbits on the non-trivial branches.
#   bash tests/apps/ssm_parametric.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
small=(--set mesh.elements=4 --no-plots)
# A config of the same model with another parametric map.
with_map() {  # with_map NAME 'parametric: {...}'
  sed "s|parametric: {axial_load: tip_axial}|$2|" "$root/data/configs/vonkarman-beam-parametric.yaml" > "$work/$1.yaml"
}
fails() {  # fails EXPECTED_TEXT CONFIG [--set ...]: the run must fail and say EXPECTED_TEXT
  local expected=$1 config=$2
  shift 2
  if "$cli" ssm "$config" "${small[@]}" --out "$work/bad" "$@" 2> "$work/bad.log"; then
    echo "accepted: $config $*" >&2; exit 1
  fi
  grep -qF -- "$expected" "$work/bad.log" || { echo "no '$expected' in:" >&2; cat "$work/bad.log" >&2; exit 1; }
}
# 4 cantilever elements: 12 free DOF (u, w, theta at 4 nodes).
printf '%%%%MatrixMarket matrix coordinate real general\n3 3 1\n1 1 1.0\n' > "$work/small.mtx"
printf '%%%%MatrixMarket matrix coordinate real general\n12 12 2\n2 2 1.0\n2 3 1.0\n' > "$work/asym.mtx"
with_map small 'parametric: {matrix: small.mtx}'
fails "ssm.forcing.parametric.matrix = 3 x 3: N x N = 12 x 12" "$work/small.yaml"
with_map asym 'parametric: {matrix: asym.mtx}'
fails "a symmetric matrix" "$work/asym.yaml"
with_map dof 'parametric: {dof: 12, stiffness: 1.0}'
fails "ssm.forcing.parametric.dof = 12: a free DOF 0..11" "$work/dof.yaml"
with_map two 'parametric: {dof: 1, stiffness: 1.0, axial_load: tip_axial}'
fails "exactly one of matrix, dof (with stiffness), axial_load" "$work/two.yaml"
config="$root/data/configs/vonkarman-beam-parametric.yaml"
fails "ssm.forcing.omega_range = [0.45, 0.55]: a range around 1 (multiples of 2 omega" "$config" --set 'ssm.forcing.omega_range=[0.45,0.55]'
# The kinds of forcing exclude each other's keys (the config reader, before any computation).
fails "type parametric without loads, harmonics or output_harmonics" "$config" --set 'ssm.forcing.harmonics=[{k: 1, cos: 1}]'
fails "ssm.forcing.parametric = {axial_load: tip_axial}: type parametric (set ssm.forcing.type: parametric)" "$config" --set ssm.forcing.type=load
test ! -e "$work/bad/results.json" || ! grep -q '"parametric"' "$work/bad/results.json"

"$cli" ssm "$config" "${small[@]}" --out "$work/run" 2> "$work/run.log"
python3 - "$work/run" <<'PY'
import json, math, sys
d = json.load(open(f"{sys.argv[1]}/results.json"))["parametric"]
assert d["source"] == "axial_load" and d["modal_stiffness"] > 0, d["source"]
# The ROM's tongue is the closed form 4 omega_d |lambda - i Omega/2| / phi^T K_p phi (proportional damping: the linear
# coefficient is exact at every shift), to the solves' rounding.
for p in d["tongue"]:
    assert abs(p["eps"] - p["eps_leading_order"]) <= 1e-7 * p["eps_leading_order"], p
tip = min(p["eps"] for p in d["tongue"])
assert tip >= d["eps_min_leading_order"] * (1 - 1e-9), (tip, d["eps_min_leading_order"])
# eps = 0.07 is above the tip: the trivial branch of each order has two branch points, at the boundary's Omega at this eps.
wd, eps = d["master_frequency_rad_s"], d["eps"]
lam_re = d["eps_min_leading_order"] * d["modal_stiffness"] / (4 * wd)   # |Re lambda|
c = d["modal_stiffness"] / (4 * wd)
root = math.sqrt((eps * c) ** 2 - lam_re ** 2)
for o in d["orders"]:
    ids = {b["branch"] for b in d["branches"] if b["order"] == o}
    trivial = {i for i in ids if all(b["trivial"] for b in d["branches"] if b["order"] == o and b["branch"] == i)}
    bps = sorted(b["omega_rad_s"] for b in d["bifurcations"] if b["order"] == o and b["type"] == "branch_point" and b["branch"] in trivial)
    assert len(bps) == 2, (o, bps)
    assert abs(bps[0] - 2 * (wd - root)) < 1e-7 * wd and abs(bps[1] - 2 * (wd + root)) < 1e-7 * wd, (o, bps, wd, root)
    nontrivial = [b for b in d["branches"] if b["order"] == o and not b["trivial"]]
    assert any(b["stable"] for b in nontrivial) and any(not b["stable"] for b in nontrivial), o
# The full model: growth inside the tongue, decay outside, at the ROM's exponents to its O(eps^2) error.
h = eps * d["modal_stiffness"] / wd ** 2
for t in d["validation"]["trivial"]:
    assert (t["exponent_full"] > 0) == t["inside_tongue"], t
    # O(eps^2) at the centre h^3 omega / 16, and the monodromy tolerance 1e-7 over the period 2 pi / nu
    assert abs(t["exponent_full"] - t["exponent_rom"]) <= h ** 3 * wd / 16 + 1e-7 * t["omega_rad_s"] / (4 * math.pi), t
assert {t["inside_tongue"] for t in d["validation"]["trivial"]} == {True, False}
# Non-trivial orbits converged by shooting, stability as the ROM's, the error falling with the order.
orbits = d["validation"]["orbits"]
assert len(orbits) == 2, orbits
for o in orbits:
    assert o["converged"] and o["periodicity_defect"] < 1e-8 and o["stable_full"] == o["stable_rom"], o
    e = o["relative_error_by_order"]
    assert e[-1] < e[0], o
print("ssm parametric: ok")
PY
for f in parametric_tongue.csv parametric_branches.csv parametric_validation.csv; do test -s "$work/run/$f"; done

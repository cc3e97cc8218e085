#!/usr/bin/env bash
# End-to-end: a user's model given by files (fem/user_model.hpp). `ssmkit export` writes the
# shipped 10-element SSMTool beam as M.mtx, K.mtx, (C.mtx), force.coo, a load file and a
# model.yaml; `ssmkit ssm` and `ssmkit modes` on that config reproduce the built model's results;
# bad files and keys are clear errors with a nonzero exit.
#
# Tolerances. Both runs use bit-identical M, C, K and loads (17 significant digits round-trip
# every double; tests/fem/user_model_test.cpp checks equality) and the same force, evaluated once
# from its quadratic + cubic tensors and once at the quadrature points (equal to 1e-12 relative,
# ibid.). What else differs is rounding in the eigen solve: K is factorised by Cholesky for the
# files, in strain form (K = B^T B) for the built beam. Hence:
#  * eigenvalue k: Cholesky's backward error eps |L||L^T| moves lambda_k = w_k^2 by at most about
#    eps lambda_max(K, M), a relative 10 eps lambda_max(K, M) / w_k^2 with a factor 10 for the
#    sums; lambda_max(K, M) = lambda_max(C, M) / beta from results.json (alpha = 0 here);
#  * the SSM (backbone, FRC): every coefficient is a solve with backward error e_b (results.json,
#    per order) whose error is amplified by at most 1 / d, d = the smallest relative distance to
#    an outer resonance (results.json); the inputs carry the eigenvalues' measured difference
#    d_lambda and the force's 1e-12. So tol = 10 max(d_lambda, e_b, 1e-12) / d (about 2e-10 here;
#    a dropped tensor entry or a truncated digit moves these values by 1e-7 or more);
#  * the invariance residual r is normalised by the size of the terms that cancel in it, so a
#    relative coefficient error tol changes r by at most about tol absolutely: |dr| <= tol (1 + r).
#   bash tests/apps/user_model.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
beam="$root/data/configs/ssmtool-vonkarman-beam.yaml"
# nonautonomous_order 0: the forced response by the polar level-set sweep, on a fixed rho grid, so that the
# two runs' FRC points pair up one to one (the continuation's steps at K > 0 depend on the values they compare).
fast=(--no-plots --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false --set ssm.forcing.nonautonomous_order=0)
rm -rf "$work" && mkdir -p "$work"

# ---- export, then the same SSM from the files and from the built model --------------------------
"$cli" export "$beam" --out "$work/files" 2> "$work/export.log"
for f in M.mtx K.mtx force.coo load_body_force.mtx model.yaml; do test -s "$work/files/$f"; done
test ! -e "$work/files/C.mtx"  # Rayleigh damping stays alpha, beta in model.yaml
"$cli" ssm "$beam" --out "$work/built" "${fast[@]}" 2> "$work/built.log"
"$cli" ssm "$work/files/model.yaml" --out "$work/user" "${fast[@]}" 2> "$work/user.log"
grep -q "a user's model has no mesh: ssm.vtu" "$work/user.log"
test ! -e "$work/user/ssm.vtu" && test -s "$work/built/ssm.vtu"

# ---- C as a matrix: modes and ssm read it -------------------------------------------------------
"$cli" export "$beam" --out "$work/files_c" --damping matrix 2> "$work/export_c.log"
test -s "$work/files_c/C.mtx"
"$cli" modes "$beam" --out "$work/modes_built" > /dev/null 2> "$work/modes_built.log"
"$cli" modes "$work/files_c/model.yaml" --out "$work/modes_user" > /dev/null 2> "$work/modes_user.log"
grep -q "a user's model has no mesh: modes.vtu" "$work/modes_user.log"
"$cli" ssm "$work/files_c/model.yaml" --out "$work/user_c" "${fast[@]}" 2> "$work/user_c.log"

python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
eps = 2.0 ** -52
a = json.load(open(f"{work}/built/results.json"))
b = json.load(open(f"{work}/user/results.json"))
assert a["complete"] and b["complete"] and b["element"] == "user_model" and a["dof"] == b["dof"] == 30
beta = 1.4285714285714286e-4  # the config's damping.beta (alpha = 0)
lambda_max_k = -a["spectral_quotient"]["fastest_decay_bound"] / beta  # lambda_max(K, M) bound
def rel(x, y):
    return abs(x - y) / max(abs(x), abs(y), 1e-300)

# Eigenvalues: the a priori Cholesky bound, mode by mode.
assert len(a["eigenvalues"]) == len(b["eigenvalues"])
d_lambda = 0.0
for k, (p, q) in enumerate(zip(a["eigenvalues"], b["eigenvalues"])):
    w2 = a["natural_frequencies_rad_s"][k // 2] ** 2
    d = max(rel(p["re"], q["re"]), rel(p["im"], q["im"]))
    assert d <= 10 * eps * lambda_max_k / w2, (k, d, 10 * eps * lambda_max_k / w2)
    d_lambda = max(d_lambda, d)

# The SSM's tolerance from the runs' own backward errors and resonance distance.
e_b = max(o["max_backward_error"] for r in (a, b) for o in r["timings"]["per_order"])
dist = min(a["resonances"]["min_outer_relative_distance"], b["resonances"]["min_outer_relative_distance"])
assert e_b <= 1e-12 and dist > 1e-2, (e_b, dist)
tol = 10 * max(d_lambda, e_b, 1e-12) / dist
print(f"d_lambda = {d_lambda:.3g}, backward error = {e_b:.3g}, outer resonance distance = {dist:.3g}: tol = {tol:.3g}")

worst = {}
def close(key, x, y):
    d = rel(x, y)
    worst[key] = max(worst.get(key, 0.0), d)
    assert d <= tol, (key, x, y, d, tol)

for order in a["orders"]:
    o = str(order)
    for series, fields in (("backbone_by_order", ("amplitude", "frequency_rad_s", "damping", "rho")),
                           ("frc_by_order", ("omega_rad_s", "amplitude", "rho"))):
        pa, pb = a[series][o], b[series][o]
        assert len(pa) == len(pb) > 0, (series, o, len(pa), len(pb))
        for p, q in zip(pa, pb):
            for f in fields:
                close(series.split("_")[0], p[f], q[f])
            if series == "frc_by_order":
                assert p["stable"] == q["stable"] and p["branch"] == q["branch"], (p, q)
assert len(a["invariance_residual"]) == len(b["invariance_residual"]) == 3 * len(a["orders"])
for p, q in zip(a["invariance_residual"], b["invariance_residual"]):
    assert p["order"] == q["order"]
    close("rho", p["rho"], q["rho"])
    dr = abs(p["relative_residual"] - q["relative_residual"])
    worst["residual_abs"] = max(worst.get("residual_abs", 0.0), dr)
    assert dr <= tol * (1 + p["relative_residual"]), (p, q, dr, tol)
close("rho_trusted", a["rho_trusted"], b["rho_trusted"])
print("largest relative differences:", {k: f"{v:.2g}" for k, v in worst.items()})

# modes with C from C.mtx: frequencies as above; damping ratios from phi^T C phi, whose rounding
# (at most about 10 eps lambda_max(C, M) for an M-normalised phi) is relative to 2 zeta w.
ma = json.load(open(f"{work}/modes_built/results.json"))
mb = json.load(open(f"{work}/modes_user/results.json"))
assert "mode_shapes" in ma and "mode_shapes" not in mb
lambda_max_c = beta * lambda_max_k
for k, (w, v, za, zb) in enumerate(zip(ma["natural_frequencies_rad_s"], mb["natural_frequencies_rad_s"],
                                       ma["damping_ratios"], mb["damping_ratios"])):
    assert rel(w, v) <= 10 * eps * lambda_max_k / w ** 2, (k, w, v)
    assert abs(za - zb) <= 10 * eps * lambda_max_c / (2 * w), (k, za, zb)
# ssm with C from the file: the same slow eigenvalue (C proportional to rounding, as checked there).
c = json.load(open(f"{work}/user_c/results.json"))
assert c["complete"]
p, q = a["eigenvalues"][0], c["eigenvalues"][0]
w1 = a["natural_frequencies_rad_s"][0]
assert rel(p["im"], q["im"]) <= 10 * eps * lambda_max_k / w1 ** 2, (p, q)
assert abs(p["re"] - q["re"]) <= 10 * eps * lambda_max_c, (p, q)
PY

# ---- bad files and keys: a clear message, exit status 2 -----------------------------------------
fails() {  # fails NAME PATTERN ssmkit-arguments...: the command must fail and its message match
  local name=$1 pattern=$2
  shift 2
  local status=0
  "$cli" "$@" > /dev/null 2> "$work/$name.log" || status=$?
  if [ "$status" -ne 2 ]; then echo "$name: exit status $status, expected 2" >&2; cat "$work/$name.log" >&2; exit 1; fi
  if ! grep -Eq "$pattern" "$work/$name.log"; then echo "$name: message does not match '$pattern':" >&2; cat "$work/$name.log" >&2; exit 1; fi
}
cfg="$work/files/model.yaml"
mass_line=$(grep -n "^  mass:" "$cfg" | cut -d: -f1)
sed 's/^  mass: M.mtx/  mass: nowhere.mtx/' "$cfg" > "$work/files/missing.yaml"
fails missing "missing.yaml:$mass_line: model.mass = nowhere.mtx: need a readable file .*nowhere.mtx does not exist" \
  ssm "$work/files/missing.yaml" --out "$work/bad"
python3 - "$work/files" <<'PY'
import sys
d = sys.argv[1]
# K without its last row and column: 29 x 29.
lines = open(f"{d}/K.mtx").read().splitlines()
body = [l for l in lines[2:] if not l.startswith("%")]
entries = [l for l in body[1:] if int(l.split()[0]) < 30 and int(l.split()[1]) < 30]
open(f"{d}/K29.mtx", "w").write("%%MatrixMarket matrix coordinate real general\n" + f"29 29 {len(entries)}\n" + "\n".join(entries) + "\n")
# The tensor force with the first quadratic entry's row index out of range.
t = open(f"{d}/force.coo").read().splitlines()
q = next(i for i, l in enumerate(t) if l.startswith("quadratic")) + 1
t[q] = "31 " + t[q].split(" ", 1)[1]
open(f"{d}/force_bad.coo", "w").write("\n".join(t) + "\n")
print(q + 1, file=open(f"{d}/force_bad.line", "w"))
PY
fails size "model.stiffness = K29.mtx: need a 30 x 30 matrix \(the size of model.mass\), got 29 x 29" \
  ssm "$cfg" --set model.stiffness=K29.mtx --out "$work/bad"
fails tensor "model.force = force_bad.coo: .*force_bad.coo:$(cat "$work/files/force_bad.line"): .*1\.\.30" \
  modes "$cfg" --set model.force=force_bad.coo --out "$work/bad"
sed 's/^  stiffness: K.mtx/  stiffness: K.mtx\n  stifness: K.mtx/' "$cfg" > "$work/files/unknown.yaml"
fails unknown "unknown.yaml:$((mass_line + 2)): model.stifness = K.mtx: unknown key; expected one of \{amplitude_scale, damping, force, loads, mass, outputs, stiffness\}" \
  ssm "$work/files/unknown.yaml" --out "$work/bad"
fails output "model.outputs\[0\].dof = 31: need a DOF index in 1..30" ssm "$cfg" --set "model.outputs=[{name: tip_w, dof: 31}]" --out "$work/bad"
fails mixed "element = von_karman_beam: unknown key; expected one of \{control, model, solver, ssm\}" \
  ssm "$cfg" --set element=von_karman_beam --out "$work/bad"
grep -v "^  force: \|^  amplitude_scale: " "$cfg" > "$work/files/linear.yaml"
fails linear "linear.yaml: model.amplitude_scale = \(not given\): need a typical output amplitude > 0 for a model without a nonlinear force" \
  ssm "$work/files/linear.yaml" --out "$work/bad"
fails reexport "a user's model is files already" export "$cfg" --out "$work/bad"
echo "user model end-to-end: ok"

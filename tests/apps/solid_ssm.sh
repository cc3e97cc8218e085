#!/usr/bin/env bash
# End-to-end: `ssmkit modes` and `ssmkit ssm` on the shipped MORFE beam (data/configs/morfe-beam-h27.yaml,
# 27-node hexahedra, 5,925 DOF) against MORFE's published reduced dynamics of the same model
# (MORFEproject/MORFE.jl demo/BenchmarkFerrite/reduced_dynamics_ferrite.txt, its 40 x 2 x 2 mesh):
#   [1, 0, 0, 0]   lambda = -0.0005369754008568333 + 0.5373926703531786 i
#   [2, 1, 0, 0]   c      =  4.733440432042457e-13 + 2.6305578056035377e-5 i   (p' = lambda p + c p^2 conj(p) + ...)
#   bash tests/apps/solid_ssm.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
"$cli" modes "$root/data/configs/morfe-beam-h27.yaml" --count 2 --out "$work/modes" > "$work/modes.txt"
"$cli" ssm "$root/data/configs/morfe-beam-h27.yaml" --set 'ssm.orders=[3]' --out "$work/ssm" > "$work/ssm.txt"
"$cli" ssm "$root/data/configs/morfe-beam-h27.yaml" --set 'ssm.orders=[3]' --set mesh.force_quadrature=3 --out "$work/ssm-q3" > "$work/ssm-q3.txt"
# The automatic backend by memory: one LU may hold 1 MB, below UMFPACK's estimate for the complex
# shifts of this 5,925-DOF solid, so MUMPS (complex symmetric LDL^T: about half the factor) takes
# them before any UMFPACK factorisation, and results.json says so; the SSM is the same.
"$cli" ssm "$root/data/configs/morfe-beam-h27.yaml" --set 'ssm.orders=[3]' --set solver.factorization_memory_mb=1 \
  --out "$work/ssm-mem" > "$work/ssm-mem.txt" 2> "$work/ssm-mem.log" || { cat "$work/ssm-mem.log" >&2; exit 1; }
python3 - "$work" <<'PY'
import json, math, sys
work = sys.argv[1]
modes = json.load(open(f"{work}/modes/results.json"))
assert modes["dof"] == 5925, modes["dof"]
ssm = json.load(open(f"{work}/ssm/results.json"))
assert ssm["dof"] == 5925, ssm["dof"]
lam = ssm["eigenvalues"][0]
# the same model: the eigenvalue to the eigen solvers' tolerances (1e-8 relative)
assert abs(lam["re"] + 0.0005369754008568333) < 1e-8 * 5.4e-4, lam
assert abs(lam["im"] - 0.5373926703531786) < 1e-8 * 0.54, lam
# The cubic normal-form coefficient depends on the scale of the master mode: MORFE's W_1 is the
# mass-normalised phi (ARPACK's B-normalised Ritz vector), ssmkit's s phi with v^T B v = 1, i.e.
# s^2 (alpha + 2 lambda) = 1 = s^2 2 i w_d, so gamma = c |s|^2 = c / (2 w_d). MORFE integrates the
# force with 3 x 3 x 3 points, ssmkit exactly (5 x 5 x 5); measured agreement 1.2e-7 relative.
gamma = ssm["normal_form_gamma"][0]
expected = 2.6305578056035377e-5 / (2 * 0.5373926703531786)
assert abs(gamma["im"] - expected) < 1e-6 * expected, (gamma, expected)
# with MORFE's own rule (mesh.force_quadrature=3) the difference left is the solvers' (measured 4.7e-9)
gamma3 = json.load(open(f"{work}/ssm-q3/results.json"))["normal_form_gamma"][0]
assert abs(gamma3["im"] - expected) < 5e-8 * expected, (gamma3, expected)
assert abs(gamma3["im"] - expected) < abs(gamma["im"] - expected), (gamma3, gamma)
# the real part (light mass-proportional damping's share) is tiny in both: MORFE 4.7e-13, ssmkit 4.4e-13
assert 0 < gamma["re"] < 1e-7 * expected, gamma
mem = json.load(open(f"{work}/ssm-mem/results.json"))
if mem["solver"]["auto_probes"]:  # a build with MUMPS
    probe = mem["solver"]["auto_probes"][0]
    assert probe["reason"] == "memory_estimate" and probe["chosen"] == "mumps" and probe["complex_shifts"], probe
    assert probe["memory_limit_mb"] == 1 and probe["umfpack_estimate_mb"] > 1, probe
    assert probe["mumps_estimate_mb"] < probe["umfpack_estimate_mb"], probe  # neither fits 1 MB: the smaller
    assert mem["solver"]["shifts_by_backend"].get("umfpack", 0) == 0 and mem["solver"]["shifts_by_backend"]["mumps"] > 0, mem["solver"]
    # The same SSM on another backward-stable factorisation: gamma to rounding (1e-9 leaves room).
    g = mem["normal_form_gamma"][0]
    assert abs(g["im"] - gamma["im"]) <= 1e-9 * abs(gamma["im"]), (g, gamma)
else:
    assert mem["solver"]["shifts_by_backend"].get("mumps", 0) == 0, mem["solver"]
vtu = open(f"{work}/ssm/ssm.vtu").read()
assert 'NumberOfCells="160"' in vtu, "160 hexahedra"
print("solid ssm end-to-end OK: gamma", gamma["im"], "vs MORFE", expected)
PY

#!/usr/bin/env bash
# End-to-end: `ssmkit control` on the shipped control config at 30 elements (90 DOF, seconds):
# results.json has the documented keys with one entry per amplitude, each design either checked
# on the full model (RMSE after the transient, within the 2 % target where the beam is linear:
# the smallest amplitude) or reported by its status with null numbers; CSV files are written;
# a fit cut at one iteration and a loop leaving its divergence bound are reported as failed, never
# as results; bad input (a law of another period, an output on a clamped DOF, an unknown key) is a
# clear error with exit status 2 (a law with more free unknowns than samples: after the SSM, at
# the fit); `ssmkit run --help` describes the main job.
#   bash tests/apps/control.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
config="$root/data/configs/vonkarman-beam-control.yaml"
# 10 % damping by the velocity gain: the transient from rest is e^-6 of the start after 10 periods.
small=(--set mesh.elements=30 --set control.ssm_order=3 --set control.parametric_order=1 --set control.damping_ratio=0.1
       --set control.check.periods=12 --set control.check.measure_periods=2 --set control.check.relative_tolerance=1e-6
       --set "control.reference.amplitudes=[0.0005,0.005]")

"$cli" control "$config" "${small[@]}" --out "$work/ok" >"$work/ok.txt" 2>"$work/ok.log"
cat "$work/ok.txt"
if "$python" -c "import matplotlib" 2>/dev/null; then
  for png in tracking.png error_vs_amplitude.png; do
    [ -s "$work/ok/$png" ] || { echo "missing plot $png"; exit 1; }
  done
else
  grep -q "no plots" "$work/ok.log" || { echo "plots skipped without a message"; exit 1; }
fi
grep -q "SSM design RMSE" "$work/ok.txt" || { echo "no summary table"; exit 1; }
grep -q "amplitude 1/2" "$work/ok.log" || { echo "no progress lines"; exit 1; }
"$python" - "$work/ok" <<'PY'
import csv, json, math, os, sys
out = sys.argv[1]
r = json.load(open(f"{out}/results.json"))
for key in ("dof", "ssm_order", "control_coefficients", "rmse_rel_ssm", "rmse_rel_linear", "reference_amplitude", "timings", "cases", "ssm_rom"):
    assert key in r, key
assert r["dof"] == 90 and r["ssm_order"] == 3, (r["dof"], r["ssm_order"])
assert r["reference_amplitude"] == [0.0005, 0.005], r["reference_amplitude"]
for key in ("rmse_rel_ssm", "rmse_rel_linear", "control_coefficients", "cases"):
    assert len(r[key]) == 2, key
for key in ("assembly_s", "spectrum_s", "ssm_s", "ssm_rom_s", "linear_rom_s", "fits_s", "checks_s", "total_s"):
    assert key in r["timings"], key
for c, e_ssm, e_lin in zip(r["cases"], r["rmse_rel_ssm"], r["rmse_rel_linear"]):
    for d, e in ((c["ssm"], e_ssm), (c["linear"], e_lin)):
        # A number only for a design that converged and ran bounded on the full model.
        assert (e is not None) == (d["status"] == "ok"), (d["status"], e)
        if d["status"] == "ok":
            assert d["fit"]["converged"] and d["full_model"]["success"], d
            assert abs(d["full_model"]["relative_rmse"] - e) < 1e-15
            assert len(d["coefficients"]) == r["law"]["coefficients"]
# At 0.5 mm (half the thickness) the beam is nearly linear (its nonlinear damping adds ~1e-4 to the
# loop's 0.1): the linear design tracks on the full model to the 2 % target after 10 periods from rest.
small = r["cases"][0]["linear"]
assert small["status"] == "ok", small
assert r["rmse_rel_linear"][0] < 0.02, r["rmse_rel_linear"]
rows = list(csv.DictReader(open(f"{out}/sweep.csv")))
assert len(rows) == 2 and float(rows[0]["reference_amplitude"]) == 0.0005, rows
t = list(csv.DictReader(open(f"{out}/tracking.csv")))
assert len(t) == 12 * 64 + 1, len(t)
assert not [f for f in os.listdir(out) if f.endswith(".tmp")]
PY

# Failures are reported as failures: a fit cut at one iteration, a loop past its divergence bound.
"$cli" control "$config" "${small[@]}" --set control.fit.max_iterations=1 --set "control.reference.amplitudes=[0.005]" \
  --out "$work/cut" --no-plots >"$work/cut.txt" 2>"$work/cut.log"
cat "$work/cut.txt"
"$cli" control "$config" "${small[@]}" --set control.check.divergence_bound=1e-6 --set "control.reference.amplitudes=[0.0005]" \
  --out "$work/div" --no-plots >"$work/div.txt" 2>"$work/div.log"
cat "$work/div.txt"
"$python" - "$work" <<'PY'
import json, sys
work = sys.argv[1]
cut = json.load(open(f"{work}/cut/results.json"))
for d in (cut["cases"][0]["ssm"], cut["cases"][0]["linear"]):
    assert d["status"] == "fit failed" and not d["fit"]["converged"] and d["message"], d
    assert d["coefficients"] is None and "full_model" not in d, d
assert cut["rmse_rel_ssm"] == [None] and cut["rmse_rel_linear"] == [None]
div = json.load(open(f"{work}/div/results.json"))
for d in (div["cases"][0]["ssm"], div["cases"][0]["linear"]):
    assert d["status"] == "diverged" and d["full_model"]["diverged"], d
    assert "relative_rmse" not in d["full_model"], d
assert div["rmse_rel_ssm"] == [None] and div["rmse_rel_linear"] == [None]
PY
grep -q "fit failed" "$work/cut.txt" || { echo "the table does not say the fit failed"; exit 1; }
grep -q "diverged" "$work/div.txt" || { echo "the table does not say the loop diverged"; exit 1; }

# Bad input: a clear message naming the key, exit status 2, before any computation.
expect_error() {  # expect_error NAME PATTERN ARGS...
  local name=$1 pattern=$2
  shift 2
  set +e
  "$cli" control "$config" --set mesh.elements=60 "$@" --out "$work/$name" --no-plots >"$work/$name.txt" 2>&1
  local status=$?
  set -e
  cat "$work/$name.txt"
  [ "$status" -eq 2 ] || { echo "$name: expected exit status 2, got $status"; exit 1; }
  grep -q -- "$pattern" "$work/$name.txt" || { echo "$name: the error does not mention $pattern"; exit 1; }
}
expect_error period "control.law.frequency" --set control.law.frequency=2
expect_error clamped "outputs" --set "outputs=[{name: tip_w, x: 0.0, direction: w}]"
expect_error nodof "outputs" --set "outputs=[{name: tip_w, x: 0.37, direction: w}]"
expect_error unknown "control.gain" --set control.gain=3
expect_error actuator "control.actuator" --set control.actuator=nothing
expect_error samples "free unknowns" --set control.fit.steps_per_period=8 --set control.law.fit_gains=true

"$cli" run --help >"$work/run_help.txt"
grep -q "embedded" "$work/run_help.txt" || { echo "run --help does not describe the embedded default"; exit 1; }
grep -q -- "--out" "$work/run_help.txt" || { echo "run --help has no --out"; exit 1; }
echo "control.sh: OK"

#!/usr/bin/env bash
# End-to-end: `ssmkit pendulum` on its defaults, then results.json checked against the design
# targets (the paper's RMSE with the O(eps) ROM, within 1.5x of the law family's floor; all
# measured on the full pendulum in closed loop with CVODE), the CSV files and the bad-input path.
# Usage: pendulum.sh SSMKIT_BINARY WORK_DIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python

"$cli" pendulum --out "$work/out" --no-plots >"$work/stdout.txt"
cat "$work/stdout.txt"

"$python" - "$work/out" <<'PY'
import csv, json, math, os, sys
out = sys.argv[1]
r = json.load(open(os.path.join(out, "results.json")))
keys = ["eigenvalues", "spectral_quotient", "ssm_order", "control_coefficients", "rmse_theta_deg",
        "rmse_thetadot_rad_s", "rmse_theta_deg_from_minus180", "rom_fom_max_deviation_deg",
        "rmse_theta_deg_by_eps_order", "wall_time_s"]
missing = [k for k in keys if k not in r]
assert not missing, "missing keys %s" % missing
ev = sorted(e["re"] for e in r["eigenvalues"])
# lambda^2 + 35 lambda + 9.81 = 0: -34.7170 and -0.28257 (closed form)
assert abs(ev[0] + 34.7174) < 1e-3 and abs(ev[1] + 0.28257) < 1e-4, ev
assert all(abs(e["im"]) < 1e-12 for e in r["eigenvalues"])
assert r["spectral_quotient"] == 122, r["spectral_quotient"]
c = r["control_coefficients"]
assert len(c) == 6 and all(math.isfinite(x) for x in c), c
by = {int(k): v for k, v in r["rmse_theta_deg_by_eps_order"].items()}
# Paper level with the O(eps) ROM; within 1.5x of the family's floor (0.047 deg) for the best order.
assert by[1] <= 0.49, by
assert min(by.values()) <= 0.07, by
assert r["rmse_theta_deg"] <= 0.07, r["rmse_theta_deg"]
floor = r["full_model_design"]
# Against the family's floor measured in this run (same law, fitted on the full model): the
# ROM-designed law is within 1.5x of it in theta (measured 1.03x) and thetadot (measured 0.99x),
# and from -180 deg, where the transient is not part of the fit, within 3x (measured 2.1x).
# The paper's figures (0.49 deg, 0.19 rad/s) are 10 and 25 times these.
assert r["rmse_thetadot_rad_s"] <= 1.5 * floor["rmse_thetadot_rad_s"], (r["rmse_thetadot_rad_s"], floor)
assert r["rmse_theta_deg_from_minus180"] <= 3 * floor["rmse_theta_deg_from_minus180"], (r["rmse_theta_deg_from_minus180"], floor)
assert r["rmse_theta_deg"] >= floor["rmse_theta_deg"] * 0.999  # the floor is a floor
# ROM vs FOM after the transient: measured 8.4e-4 deg (eps^3 ROM, SSM order 7). A ROM whose
# prediction is off by 0.01 deg (12x that, a fifth of the tracking RMSE) would no longer be the
# model the law was designed on; the old bound of 1 deg was 1200 times the measured value.
assert 0 <= r["rom_fom_max_deviation_deg"] < 0.01, r["rom_fom_max_deviation_deg"]
assert r["rom_periodic_orbit"]["converged"] and r["rom_periodic_orbit"]["stable"]
assert r["rom_periodic_orbit"]["residual"] < 1e-9
assert r["integrator"] == "cvode-bdf", r["integrator"]
assert r["wall_time_s"] > 0
# The CSVs are what the figures and any reader use: recompute every reported figure from them.
# Values are printed with 9 significant digits (relative rounding 5e-10), t with 4 decimals
# (exact on the 5 ms grid), so an RMSE recomputed from them agrees to ~1e-9 relative; 1e-7
# leaves room for the summation order and still catches any other window, sample or unit.
def close(a, b, rel=1e-7, abs_=1e-12):
    return abs(a - b) <= rel * abs(b) + abs_
for name, rmse_key, rmsedot_key, dev_key in (
        ("tracking_from_0.csv", "rmse_theta_deg", "rmse_thetadot_rad_s", "rom_fom_max_deviation_deg"),
        ("tracking_from_minus180.csv", "rmse_theta_deg_from_minus180", "rmse_thetadot_rad_s_from_minus180",
         "rom_fom_max_deviation_deg_from_minus180")):
    with open(os.path.join(out, name), newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames[:6] == ["t", "theta_ref", "theta_fom", "theta_rom", "thetadot_fom", "u"], reader.fieldnames
        rows = [{k: float(v) for k, v in row.items()} for row in reader]
    assert len(rows) == 2001, len(rows)  # t = 0, 0.005, ..., 10 s
    assert all(abs(row["t"] - 0.005 * k) < 1e-9 for k, row in enumerate(rows))
    assert abs(rows[0]["theta_fom"] - (0.0 if name.endswith("_0.csv") else -180.0)) < 1e-9
    # The reference against its definition: theta* = 30 deg + 60 deg sin(pi t), its derivative
    # (60 deg in rad) pi cos(pi t) in rad/s; both to the 9 printed digits.
    for row in rows:
        t = row["t"]
        assert abs(row["theta_ref"] - (30 + 60 * math.sin(math.pi * t))) < 1e-6, row
        assert abs(row["thetadot_ref"] - math.radians(60) * math.pi * math.cos(math.pi * t)) < 1e-8, row
    window = [row for row in rows if 4.0 - 1e-9 <= row["t"] <= 10.0 + 1e-9]
    assert len(window) == 1201, len(window)
    rmse = math.sqrt(sum((row["theta_fom"] - row["theta_ref"]) ** 2 for row in window) / len(window))
    rmsedot = math.sqrt(sum((row["thetadot_fom"] - row["thetadot_ref"]) ** 2 for row in window) / len(window))
    deviation = max(abs(row["theta_rom"] - row["theta_fom"]) for row in window)
    assert close(rmse, r[rmse_key]), (name, rmse, r[rmse_key])
    assert close(rmsedot, r[rmsedot_key]), (name, rmsedot, r[rmsedot_key])
    # The deviation is a difference of two ~30 deg values printed to 9 digits: 1e-6 deg absolute.
    assert abs(deviation - r[dev_key]) < 1e-6, (name, deviation, r[dev_key])
    print("%s: recomputed RMSE %.6g deg (results.json %.6g), RMSE(thetadot) %.6g rad/s, ROM-FOM %.3g deg"
          % (name, rmse, r[rmse_key], rmsedot, deviation))
assert r["complete"] is True, r.get("stages_done")  # written last, after every stage
print("results.json OK: rmse by eps order", by)
PY

# Bad input: an unsupported eps order is a clear error naming the field (exit status 2).
set +e
"$cli" pendulum --out "$work/bad" --eps-order 7 --max-eps-order 7 --no-plots >"$work/bad.txt" 2>&1
status=$?
set -e
cat "$work/bad.txt"
[ "$status" -eq 2 ] || { echo "expected exit status 2, got $status"; exit 1; }
grep -q "eps_order" "$work/bad.txt" || { echo "error does not name eps_order"; exit 1; }
# The job with its plots, when matplotlib is there (`ssmkit run` is the beam control job now: control.sh).
"$cli" pendulum --out "$work/run" >"$work/run.txt"
[ -s "$work/run/results.json" ] || { echo "pendulum wrote no results.json"; exit 1; }
if "$python" -c "import matplotlib" 2>/dev/null; then
  for png in tracking.png start_minus180.png ssm_phase_plane.png; do
    [ -s "$work/run/$png" ] || { echo "missing plot $png"; exit 1; }
  done
fi
echo "pendulum.sh: OK"

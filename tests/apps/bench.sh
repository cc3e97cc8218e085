#!/usr/bin/env bash
# End-to-end: `ssmkit bench` on its smallest cases (a beam of 999 DOF, MORFE's H27 solid beam of
# 1,425 DOF, a plate of 870, 2-D SSMs to O(7), each in a child process): results.json has the documented keys, the counts agree
# with each other (every distinct shift one factorisation; the limit line is the measured single
# factorisation times the shifts plus the solves), the invariance residual is small at 0.1
# thickness, the memory estimate made before each SSM is an upper bound of the measured peak RSS
# within 1.6x (not checked in a build with AddressSanitizer, whose own memory is in the peak), the MORFE-anchored case's ratio is its SSM time over the anchor's published
# seconds on the same model, CSV and markdown are written; a budget below the estimate skips the case before its
# SSM with a message (and still writes results); the control case reports the control job's own
# full-model figures; an unknown case or a bad flag is a clear error.
#   bash tests/apps/bench.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
"$cli" bench --cases beam-1e3-2d-o7,solid-1425-2d-o7,plate-1e3-2d-o7 --threads 2 --no-plots --out "$work/one" \
  > "$work/one.md" 2> "$work/one.log"
anchors=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../data/anchors" && pwd)
python3 - "$work" "$anchors" <<'PY'
import csv, json, sys
work, anchors = sys.argv[1], sys.argv[2]
r = json.load(open(f"{work}/one/results.json"))
assert [c["name"] for c in r["cases"]] == ["beam-1e3-2d-o7", "solid-1425-2d-o7", "plate-1e3-2d-o7"], r
# The memory estimate (held RSS of a trimmed heap + coefficients and composer data + workspace +
# per lane the resident memory one factorisation at the representative shift adds, measured on
# the lane's own thread, made before the SSM) bounds the measured peak: its terms are bounds (a
# second coefficient set for the ablations, twice the widest order's coefficient vectors as
# workspace, every lane's factorisation at once), which on these cases left it 1.05-1.13x the peak
# (the solid 1.13x in four runs; 1.04-1.06x in four at 5,925 DOF, 1.09x at 19,197); 1.6x allows
# the beams' and plates' run-to-run spread, and the solid case is held to the 3-D target, within
# 20 % of its peak. Under
# AddressSanitizer (`./ssmkit test --sanitize`) the peak also holds the sanitizer's shadow memory
# (an eighth of every mapped byte) and its quarantine of freed blocks (up to 256 MB), which no
# estimate of ssmkit's own memory contains: there the bound is not checked, and the run says so.
sanitized = r["address_sanitizer"]
assert sanitized in (True, False), r["address_sanitizer"]
if sanitized:
    print("bench: built with AddressSanitizer: the memory estimate >= peak RSS check is skipped "
          "(the peak includes the sanitizer's shadow memory and quarantine)")
for c in r["cases"]:
    # The SSM's own peak (the high-water mark when it is done): the reduced dynamics after it
    # cache the forced parts' factors, which the estimate does not count.
    e, peak = c["memory_estimate_mb"], c["ssm_peak_rss_mb"]
    assert peak <= c["peak_rss_mb"], c
    if not sanitized:
        assert peak <= e <= (1.2 if c["model"] == "solid" else 1.6) * peak, (c["name"], e, peak)
    assert abs(c["memory_estimate_ratio"] - e / peak) <= 1e-9 * e / peak
# The MORFE anchor: the SSM seconds over MORFE's per-order seconds, summed over orders 2..7.
a = c = r["cases"][1]["anchor"]
morfe = json.load(open(f"{anchors}/morfe.json"))["cases"]["morfe_beam_h27_1425_2d_o7"]
assert a["name"] == "morfe_beam_h27_1425_2d_o7" and a["hardware"] == morfe["hardware"] and a["anchor_dof"] == r["cases"][1]["dof"] == 1425
assert a["same_model"] is True and morfe["same_model"] is True and r["cases"][1]["model"] == "solid", a
# The solid case is a 2-D SSM to O(7) like MORFE's: 18 shifts, one factorisation each.
assert r["cases"][1]["distinct_shifts"] == 18 == r["cases"][1]["factorizations"], r["cases"][1]
assert abs(a["anchor_seconds"] - sum(morfe["seconds_per_order"].values())) <= 1e-9 * a["anchor_seconds"]
ssm_seconds = sum(o["seconds"] for o in r["cases"][1]["stages"]["ssm_per_order"])
assert abs(a["time_ratio"] - ssm_seconds / a["anchor_seconds"]) <= 1e-9 * a["time_ratio"], a
assert "memory_ratio" not in a  # MORFE publishes no peak memory
c = r["cases"][0]
for key in ("name", "model", "dof", "nnz", "ssm_dim", "order", "ssm_time_s", "total_time_s", "peak_rss_mb", "factorizations",
            "solves", "limit_ratio", "limit_s", "one_factorization_s", "distinct_shifts", "invariance_residual", "stages"):
    assert key in c, key
assert c["name"] == "beam-1e3-2d-o7" and c["model"] == "beam" and c["dof"] == 999 and c["ssm_dim"] == 2 and c["order"] == 7, c
# A 2-D SSM to O(7) solves floor(k/2) + 1 coefficients at order k, one shift each: 2+2+3+3+4+4.
assert c["distinct_shifts"] == 18, c["distinct_shifts"]
# Every distinct shift exactly one factorisation (counted for the SSM alone, before the residual check).
assert c["factorizations"] == c["distinct_shifts"], (c["factorizations"], c["distinct_shifts"])
assert abs(c["limit_s"] - (c["one_factorization_s"] * c["distinct_shifts"] + c["solve_work_s"])) <= 1e-9 * c["limit_s"]
assert abs(c["limit_ratio"] - c["ssm_time_s"] / c["limit_s"]) <= 1e-9 * c["limit_ratio"]
assert 0 < c["ssm_time_s"] <= c["total_time_s"]
assert c["peak_rss_mb"] > 1
# O(7) at 0.1 thickness: the residual is ~(0.1)^8 relative (it is 4e-13 here); 1e-8 is far from both.
assert c["invariance_residual"] < 1e-8, c["invariance_residual"]
assert [o["order"] for o in c["stages"]["ssm_per_order"]] == [2, 3, 4, 5, 6, 7]
# The 2-D cases' reduced dynamics (ssm::study_reduced_dynamics at the config's forcing): the stages,
# and the study's own keys (those of `ssmkit ssm`'s results.json) in NAME-ssm.json.
for stage in ("assembly_s", "eigen_s", "ssm_s", "reduced_dynamics_s", "forced_part_s", "residual_s"):
    assert stage in c["stages"], stage
assert c["backbone_points"] > 0 and c["frc_points"] > 0, c
study = json.load(open(c["study_output"]))
for key in ("master_modes", "resonances", "normal_form_gamma", "rho_trusted", "backbone", "frc", "invariance_residual"):
    assert key in study, key
assert len(study["backbone"]) == c["backbone_points"] and len(study["frc"]) == c["frc_points"], (len(study["backbone"]), c)
# The tensor ablation of this case: the same SSM with the force as global COO tensors.
ab = c["ablations"]["c_global_tensors"]
assert ab["nonlinearity_s"] > 0 and ab["element_nonlinearity_s"] > 0
rows = list(csv.DictReader(open(f"{work}/one/results.csv")))
assert [int(x["dof"]) for x in rows] == [999, 1425, 870] and float(rows[0]["memory_estimate_mb"]) > 0
assert rows[1]["anchor_time_ratio"] != "" and rows[0]["anchor_time_ratio"] == ""
md = open(f"{work}/one/results.md").read()
assert "beam-1e3-2d-o7" in md and "| case |" in md and "| solid-1425-2d-o7 | MORFE.jl" in md
# A budget between what the case holds before its SSM and its estimate: skipped there.
e = r["cases"][0]["memory_estimate"]
open(f"{work}/budget", "w").write(str(0.5 * (e["held_rss_mb"] + e["estimate_mb"])))
PY
grep -q "beam-1e3-2d-o7: 999 DOF" "$work/one.log"
grep -q "solid-1425-2d-o7: .*x the SSM time of MORFE.jl .* on Apple M2 Pro" "$work/one.log"

# The control case: the control job of `ssmkit run` at 1,002 DOF (A = 6 mm) inside the suite. Its
# figures are the job's own (its results.json, written next to the case) and they are full-model
# errors: the target, <= 2 % for the SSM design where the linear design errs >= 10 %
# (measured 0.52 % and 15.6 %, as at 10^4 DOF).
"$cli" bench --cases control-beam-1e3 --no-plots --out "$work/ctl" > "$work/ctl.md" 2> "$work/ctl.log"
python3 - "$work/ctl" <<'PY'
import json, sys
out = sys.argv[1]
c = json.load(open(f"{out}/results.json"))["cases"][0]
for key in ("name", "model", "dof", "nnz", "ssm_dim", "order", "ssm_time_s", "total_time_s", "peak_rss_mb", "factorizations",
            "solves", "limit_ratio", "stages", "control"):
    assert key in c, key
job = json.load(open(f"{c['job_output']}/results.json"))
assert c["dof"] == job["dof"] == 1002 and c["ssm_time_s"] == job["timings"]["ssm_s"], c
assert c["factorizations"] == job["solver"]["ssm"]["factorizations"] + job["solver"]["eps_part"]["factorizations"] > 0
k = c["control"]
assert k["ssm"]["rmse_rel"] == job["rmse_rel_ssm"][0] and k["linear"]["rmse_rel"] == job["rmse_rel_linear"][0], (k, job)
assert k["ssm"]["status"] == "ok" and k["linear"]["status"] == "ok", k
assert k["ssm"]["rmse_rel"] <= 0.02 and k["linear"]["rmse_rel"] >= 0.10, k
for stage in ("assembly_s", "eigen_s", "ssm_s", "eps_part_s", "fit_ssm_s", "fit_linear_s", "check_ssm_s", "check_linear_s"):
    assert c["stages"][stage] > 0, stage
PY
grep -q "control-beam-1e3: 1002 DOF, .*full-model RMSE at 6 mm: SSM design" "$work/ctl.log"
grep -q "| control-beam-1e3 | 1002 |" "$work/ctl.md"

# Budgets below the estimate: skipped with a message (after assembly, or before the SSM), results still written.
"$cli" bench --cases beam-1e3-2d-o7 --memory-budget-mb 1 --no-plots --out "$work/skip" 2> "$work/skip.log" > /dev/null
grep -q "skipped before its SSM: needs about" "$work/skip.log"
python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['cases'][0]; assert 'skipped' in c, c" "$work/skip/results.json"
"$cli" bench --cases beam-1e3-2d-o7 --memory-budget-mb "$(cat "$work/budget")" --no-plots --out "$work/skip2" 2> "$work/skip2.log" > /dev/null
grep -q "skipped before its SSM: needs about" "$work/skip2.log"
python3 - "$work/skip2/results.json" "$(cat "$work/budget")" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))["cases"][0]
assert "skipped" in c and "ssm_time_s" not in c and c["memory_estimate"]["estimate_mb"] > float(sys.argv[2]), c
PY

# Bad input: a clear error, nonzero exit.
if "$cli" bench --cases no-such-case --out "$work/bad" 2> "$work/bad.log"; then exit 1; fi
grep -q "case = no-such-case: one of beam-1e3-2d-o7" "$work/bad.log"
if "$cli" bench --no-such-flag 2> "$work/flag.log"; then exit 1; fi
grep -qi "no-such-flag" "$work/flag.log"
if "$cli" bench --cases beam-1e3-2d-o7 --threads -1 --out "$work/bad2" 2> "$work/threads.log"; then exit 1; fi
grep -q "threads" "$work/threads.log"
if "$cli" bench --cases beam-1e3-2d-o7 --memory-budget-mb -5 --out "$work/bad3" 2> "$work/budget.log"; then exit 1; fi
grep -q "memory-budget-mb = -5" "$work/budget.log"
echo "bench: ok"

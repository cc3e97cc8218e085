#!/usr/bin/env bash
# End-to-end: `ssmkit ssm --ranks 2` (re-launched under mpirun: rank 0 drives, rank 1 serves the
# MUMPS factorisations), and `mpirun -np 2 ssmkit ssm` launched by hand, on the shipped
# 10-element beam give the same SSM as one rank: the output
# row's coefficients Y_m = h^T w_m of every multi-index and the normal form's gamma_k agree to
# 1e-10 relative (normwise). Both runs factorise the same matrices with the same ordering; two
# ranks only regroup MUMPS's floating-point sums (fronts split over the ranks), so they differ by
# rounding amplified by the bordered systems' conditioning, ~1e-13 on this beam. Bad input is a
# clear error and never a hang (every mpirun call runs under `timeout`): --ranks -1, --ranks 2
# with UMFPACK, a missing launcher, and an error on rank 0 after the workers started.
#   bash tests/apps/mumps_ranks.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
hang=${SSMKIT_TEST_HANG_SECONDS:-300}  # seconds a run may take before it counts as hung (sanitized: tests/CMakeLists.txt)
config="$root/data/configs/ssmtool-vonkarman-beam.yaml"
quick=(--set solver.backend=mumps --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false --no-plots)
if ! "$cli" ssm "$config" "${quick[@]}" --out "$work/one" 2> "$work/one.log"; then
  grep -q "configured without MUMPS" "$work/one.log" || { cat "$work/one.log" >&2; exit 1; }
  # A build without MUMPS refuses several ranks with a clear message.
  if "$cli" ssm "$config" --ranks 2 --out "$work/two" 2> "$work/two.log"; then echo "--ranks 2 accepted without MUMPS" >&2; exit 1; fi
  grep -q "no MUMPS" "$work/two.log" || { cat "$work/two.log" >&2; exit 1; }
  echo "mumps ranks end-to-end: this build has no MUMPS: skipped (--ranks 2 refused as it should be)"
  exit 0
fi
timeout "$hang" "$cli" ssm "$config" "${quick[@]}" --ranks 2 --out "$work/two" 2> "$work/two.log" || { cat "$work/two.log" >&2; exit 1; }
# Launched by hand (as across machines, with a hostfile): --ranks defaults to mpirun's count.
flags=(--oversubscribe --bind-to none)
if [ "$(id -u)" = 0 ]; then flags+=(--allow-run-as-root); fi
timeout "$hang" mpirun -np 2 "${flags[@]}" "$cli" ssm "$config" "${quick[@]}" --out "$work/hand" 2> "$work/hand.log" ||
  { cat "$work/hand.log" >&2; exit 1; }
python3 - "$work" <<'PY'
import json, math, sys
work = sys.argv[1]
a = json.load(open(f"{work}/one/results.json"))
def solver_is(s, ranks):
    # Every shift factorised by MUMPS, no automatic probe (the backend was chosen by name).
    assert (s["backend"], s["ranks"]) == ("mumps", ranks), s
    assert set(s["shifts_by_backend"]) == {"mumps"} and s["shifts_by_backend"]["mumps"] > 0, s
    assert s["auto_probes"] == [], s
solver_is(a["solver"], 1)
def relative(x, y):
    assert len(x) == len(y) > 0, (len(x), len(y))
    d = math.sqrt(sum((p["re"] - q["re"]) ** 2 + (p["im"] - q["im"]) ** 2 for p, q in zip(x, y)))
    n = math.sqrt(sum(p["re"] ** 2 + p["im"] ** 2 for p in x))
    return d / n
for run in ("two", "hand"):
    b = json.load(open(f"{work}/{run}/results.json"))
    solver_is(b["solver"], 2)
    for key in ("output_coefficients", "normal_form_gamma"):
        r = relative(a[key], b[key])
        print(f"mumps ranks: {run}: {key}: {len(a[key])} coefficients, 1 vs 2 ranks relative difference {r:.3e}")
        assert r <= 1e-10, (run, key, r)
PY
# Bad input: a clear ssmkit error (exit 2), never a hang.
expect_error() {  # expect_error PATTERN LOG COMMAND...
  local pattern=$1 log=$2
  shift 2
  local rc=0
  timeout 120 "$@" > /dev/null 2> "$log" || rc=$?
  if [ "$rc" -ne 2 ]; then echo "expected exit 2, got $rc from: $*" >&2; cat "$log" >&2; exit 1; fi
  grep -q -- "$pattern" "$log" || { echo "no '$pattern' in:" >&2; cat "$log" >&2; exit 1; }
}
expect_error "--ranks" "$work/zero.log" "$cli" ssm "$config" "${quick[@]}" --ranks -1 --out "$work/zero"
expect_error "solver.backend" "$work/umf.log" "$cli" ssm "$config" --set solver.backend=umfpack --ranks 2 --out "$work/umf"
expect_error "openmpi-bin" "$work/nolauncher.log" env SSMKIT_MPIRUN=/nonexistent/mpirun "$cli" ssm "$config" "${quick[@]}" --ranks 2 --out "$work/x"
# rank 0 fails after the re-launch (its output folder is a file): the worker rank ends with it.
touch "$work/a-file"
expect_error "output folder" "$work/rank0.log" "$cli" ssm "$config" "${quick[@]}" --ranks 2 --out "$work/a-file"
echo "mumps ranks end-to-end: ok"

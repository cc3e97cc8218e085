#!/usr/bin/env bash
# Nothing lost: results files are written atomically, an unwritable output folder is an
# error before any computation, and a run interrupted by SIGINT keeps the files it finished and
# says which.
#   bash tests/apps/output_files.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
beam="$root/data/configs/ssmtool-vonkarman-beam.yaml"
fail() { echo "FAIL: $*"; exit 1; }

# 1. An output folder that cannot be created (a regular file in its path) and one that exists but
#    cannot be written (sysfs never takes new files, even from root; a read-only folder when not
#    root): exit status 2, the folder named, and no sign of computation (each command prints its
#    first stage before computing it: "assembling" for modes, the pendulum summary, "done" lines).
touch "$work/a_file"
if [ "$(id -u)" -eq 0 ]; then readonly_dir=/sys; else readonly_dir="$work/readonly"; mkdir "$readonly_dir"; chmod 555 "$readonly_dir"; fi
check_refused() {  # NAME OUT-DIR COMMAND...
  local name=$1 out=$2; shift 2
  set +e
  "$cli" "$@" --out "$out" >"$work/$name.out" 2>"$work/$name.err"
  local status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$name: exit status $status, expected 2; $(cat "$work/$name.err")"
  grep -qF "output folder = $out" "$work/$name.err" || fail "$name: the error does not name $out: $(cat "$work/$name.err")"
  if grep -qE "assembling|pendulum:|done|eigenvalues|wrote" "$work/$name.out" "$work/$name.err"; then
    fail "$name: computed before refusing the folder: $(cat "$work/$name.out" "$work/$name.err")"
  fi
  echo "$name: refused before computing: $(cat "$work/$name.err")"
}
check_refused modes_uncreatable "$work/a_file/out" modes "$beam" --count 2
check_refused modes_readonly "$readonly_dir" modes "$beam" --count 2
check_refused pendulum_uncreatable "$work/a_file/out" pendulum --no-plots
check_refused pendulum_readonly "$readonly_dir" pendulum --no-plots
check_refused run_readonly "$readonly_dir" run
check_refused robustness_readonly "$readonly_dir" pendulum-robustness --no-plots
[ -e "$work/a_file/out" ] && fail "created something under a file"

# 2. A finished run leaves only its results: no temporary files, permissions as the umask says.
umask 022
"$cli" modes "$beam" --count 2 --out "$work/modes" >/dev/null 2>&1
for f in results.json modes.vtu; do
  [ -s "$work/modes/$f" ] || fail "modes wrote no $f"
  [ "$(stat -c %a "$work/modes/$f")" = 644 ] || fail "$f has mode $(stat -c %a "$work/modes/$f"), expected 644"
done
leftovers=$(find "$work/modes" -name '.*' -type f | wc -l)
[ "$leftovers" -eq 0 ] || fail "temporary files left: $(ls -a "$work/modes")"
# A second run over the first replaces the files whole (rename), not by truncation in place.
inode=$(stat -c %i "$work/modes/results.json")
"$cli" modes "$beam" --count 2 --out "$work/modes" >/dev/null 2>&1
[ "$(stat -c %i "$work/modes/results.json")" != "$inode" ] || fail "results.json was rewritten in place"

# 3. SIGINT during pendulum-robustness (one table row block per damping, rewritten after each):
#    after the first damping is reported done, interrupt. The run stops at the next stage boundary
#    with exit status 130, names robustness.csv as kept, and the CSV holds exactly the rows of the
#    dampings reported done (6 eps-order x amplitude rows each), every row complete; robustness.json
#    (written only at the end) does not exist.
dampings=(7 10 15 20 35 50)
set -m  # the run gets its own process group and, unlike a plain background job, takes SIGINT
"$cli" pendulum-robustness --out "$work/robust" --dampings "${dampings[@]}" --amplitudes 5 10 20 --eps-orders 1 3 \
  --no-plots >"$work/robust.out" 2>"$work/robust.err" &
pid=$!
set +m
for _ in $(seq 1 600); do
  grep -q "done" "$work/robust.out" 2>/dev/null && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
grep -q "done" "$work/robust.out" || fail "no damping finished within 60 s: $(cat "$work/robust.out" "$work/robust.err")"
kill -INT "$pid"
set +e
wait "$pid"
status=$?
set -e
cat "$work/robust.out" "$work/robust.err"
done_count=$(grep -c "done" "$work/robust.out")
[ "$done_count" -lt "${#dampings[@]}" ] || fail "the run finished before the signal reached it (choose a longer run)"
[ "$status" -eq 130 ] || fail "exit status $status after SIGINT, expected 130"
grep -q "interrupted: SIGINT received" "$work/robust.err" || fail "does not say it was interrupted"
grep -q "kept in $work/robust: robustness.csv" "$work/robust.err" || fail "does not name the kept file"
[ ! -e "$work/robust/robustness.json" ] || fail "robustness.json written by an interrupted run"
python3 - "$work/robust/robustness.csv" "$done_count" "${dampings[@]}" <<'PY'
import csv, math, sys
path, done = sys.argv[1], int(sys.argv[2])
dampings = [float(b) for b in sys.argv[3:]]
with open(path, newline="") as f:
    rows = list(csv.DictReader(f))
assert len(rows) == 6 * done, (len(rows), done)
assert sorted({float(r["damping"]) for r in rows}) == dampings[:done], rows
for r in rows:
    assert len(r) == 7 and None not in r.values(), r
    assert math.isfinite(float(r["max_error_deg"])), r  # every kept row is a finished computation
print("kept %d rows of %d finished dampings" % (len(rows), done))
PY
leftovers=$(find "$work/robust" -name '.*' -type f | wc -l)
[ "$leftovers" -eq 0 ] || fail "temporary files left after the interrupt: $(ls -a "$work/robust")"
echo "output_files.sh: OK"

#!/usr/bin/env bash
# End-to-end: `ssmkit pendulum-robustness` (the paper's ROM-vs-FOM error against forcing
# amplitude). Checks the mathematics of the truncation, not just the file:
#  - u = A sin(phi) on the odd pendulum: the periodic response is odd in A, so the eps^M ROM's
#    error is O(A^(M+2)) for odd M: log-log slope 3 at eps^1 and 5 at eps^3;
#  - at a fixed amplitude the error falls as the spectral quotient grows (paper, Fig. robustness).
# Usage: pendulum_robustness.sh SSMKIT_BINARY WORK_DIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python

"$cli" pendulum-robustness --out "$work/out" --dampings 7 15 35 --amplitudes 5 10 20 --eps-orders 1 3 --no-plots

"$python" - "$work/out/robustness.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
e = {(float(r["damping"]), int(r["eps_order"]), float(r["amplitude"])): float(r["max_error_deg"]) for r in rows}
q = {float(r["damping"]): int(r["spectral_quotient"]) for r in rows}
assert q[7.0] == 2 and q[15.0] == 20 and q[35.0] == 122, q
slope = lambda b, m, a1, a2: math.log(e[(b, m, a2)] / e[(b, m, a1)]) / math.log(a2 / a1)
s1 = [slope(15.0, 1, 5, 10), slope(15.0, 1, 10, 20)]
s3 = [slope(15.0, 3, 5, 10), slope(15.0, 3, 10, 20)]
print("log-log slopes at b = 15: eps^1", s1, "eps^3", s3)
assert all(2.7 <= s <= 3.3 for s in s1), s1
# the next odd term (A^7) already bends the eps^3 curve at 20 N m: slope between 4.4 and 5.5
assert all(4.4 <= s <= 5.5 for s in s3), s3
assert e[(7.0, 1, 10)] > e[(15.0, 1, 10)] > e[(35.0, 1, 10)], [e[(b, 1, 10)] for b in (7.0, 15.0, 35.0)]
print("robustness OK")
PY
echo "pendulum_robustness.sh: OK"

#!/usr/bin/env bash
# scripts/plot_ssm.py on tiny CSV files: backbone.png and frc.png (with and without validation.csv)
# are whole PNGs of the figure's size, written atomically (no temporary left behind); a CSV
# without a needed column fails with exit status 1 and names the column.
#   bash tests/apps/plot_ssm.sh path/to/ssmkit WORKDIR   (the CLI is not used)
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
rm -rf "$work" && mkdir -p "$work/full" "$work/bare" "$work/bad"
# The first python3 that has matplotlib (the script exits 3 when it has none).
py=""
for candidate in python3 /usr/bin/python3; do
  if "$candidate" -c "import matplotlib" 2>/dev/null; then py=$candidate; break; fi
done
[ -n "$py" ] || { echo "plot_ssm.sh: no python3 with matplotlib"; exit 1; }
"$py" - "$work" <<'PY'
import math, os, sys
work = sys.argv[1]
# Linear-oscillator-like FRC (one branch) and a Duffing-like S curve with an unstable middle (branch 1).
w0, zeta = 1.0, 0.02
with open(os.path.join(work, "full", "frc.csv"), "w") as f:
    f.write("omega_rad_s,amplitude,stable,branch\n")
    for i in range(41):
        W = 0.9 + 0.2 * i / 40
        f.write("%r,%r,1,0\n" % (W, 0.01 / math.hypot(w0 * w0 - W * W, 2 * zeta * w0 * W)))
    for i in range(61):  # x = amplitude, Omega(x) folds back: stable, unstable, stable
        x = 0.1 + 0.9 * i / 60
        W = 1.0 + 0.3 * x - 0.25 * math.sin(math.pi * x)
        stable = "true" if (x < 0.35 or x > 0.75) else "false"
        f.write("%r,%r,%s,1\n" % (W, x, stable))
with open(os.path.join(work, "full", "backbone.csv"), "w") as f:
    f.write("amplitude,frequency_rad_s,damping\n")
    for i in range(21):
        a = i / 20
        f.write("%r,%r,%r\n" % (a, w0 + 0.1 * a * a, zeta * (1 + 0.2 * a)))
with open(os.path.join(work, "full", "validation.csv"), "w") as f:
    f.write("omega_rad_s,amplitude_rom,amplitude_full\n0.95,0.1,0.101\n1.0,0.25,0.248\n1.05,0.1,nan\n")
# bare: an FRC only (reordered columns), no backbone and no validation
with open(os.path.join(work, "bare", "frc.csv"), "w") as f:
    f.write("branch,stable,amplitude,omega_rad_s\n0,1,0.1,0.9\n0,1,0.3,1.0\n0,0,0.2,1.05\n")
with open(os.path.join(work, "bad", "frc.csv"), "w") as f:
    f.write("omega_rad_s,amplitude,branch\n1,0.1,0\n")
PY
"$py" "$root/scripts/plot_ssm.py" "$work/full"
"$py" "$root/scripts/plot_ssm.py" "$work/bare"
set +e
"$py" "$root/scripts/plot_ssm.py" "$work/bad" 2> "$work/bad.err"
status=$?
set -e
[ "$status" -eq 1 ] || { echo "bad CSV: exit status $status, expected 1"; exit 1; }
grep -q "lacks column(s) stable" "$work/bad.err" || { cat "$work/bad.err"; exit 1; }
"$py" - "$work" <<'PY'
import os, struct, sys, zlib
work = sys.argv[1]
def png_size(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    assert data[-12:-8] == b"\x00\x00\x00\x00" and data[-8:-4] == b"IEND", path + ": truncated"
    return struct.unpack(">II", data[16:24])
# figsize (7, 4.8) and (8, 4) inches at 110 dpi
assert png_size(os.path.join(work, "full", "frc.png")) == (770, 528), png_size(os.path.join(work, "full", "frc.png"))
assert png_size(os.path.join(work, "full", "backbone.png")) == (880, 440)
assert png_size(os.path.join(work, "bare", "frc.png")) == (770, 528)
assert not os.path.exists(os.path.join(work, "bare", "backbone.png"))
assert not os.path.exists(os.path.join(work, "bad", "frc.png"))
for d in ("full", "bare", "bad"):
    left = [n for n in os.listdir(os.path.join(work, d)) if n.endswith(".tmp")]
    assert not left, left
print("plot_ssm OK")
PY

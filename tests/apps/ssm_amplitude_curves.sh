#!/usr/bin/env bash
# End-to-end: the `ssm.forcing.amplitude_curves` key of `ssmkit ssm` (apps/ssmkit/ssm_config.hpp). Bad curves are
# errors naming the key, the value and what was expected, before any computation; on a 4-element beam a curve at
# fixed Omega runs from the linear response at eps = 0 to eps_max, is written to results.json and to
# amplitude_curve_0.csv (one row per point), and where it crosses the study's eps its fixed points are the
# Omega-response's at that Omega (its amplitudes within the FRC's chords there): three between the FRC's folds.
#   bash tests/apps/ssm_amplitude_curves.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
config="$root/data/configs/ssmtool-vonkarman-beam.yaml"
source "$root/tests/apps/ssm_fails.bash"  # fails EXPECTED_TEXT [--set ...]: the run of $config fails saying it
fails "ssm.forcing.amplitude_curves[0].omega = 1.2: a multiple of the first master's frequency inside ssm.forcing.omega_range [0.9, 1.1]" \
  --set 'ssm.forcing.amplitude_curves=[{omega: 1.2, eps_max: 1.0e-3}]'
fails "ssm.forcing.amplitude_curves[1].eps_max = 0: a positive amplitude" \
  --set 'ssm.forcing.amplitude_curves=[{omega: 1.0, eps_max: 1.0e-3}, {omega: 1.0, eps_max: 0}]'
fails "ssm.forcing.amplitude_curves[0] = {omega: 1.0}: a map with omega and eps_max" --set 'ssm.forcing.amplitude_curves=[{omega: 1.0}]'
fails "ssm.forcing.amplitude_curves[0].step" --set 'ssm.forcing.amplitude_curves=[{omega: 1.0, eps_max: 1.0e-3, step: 2}]'
fails "ssm.forcing.amplitude_curves = 3 curve(s): nonautonomous_order > 0" --set ssm.forcing.nonautonomous_order=0 \
  --set 'ssm.forcing.amplitude_curves=[{omega: 1.0, eps_max: 1.0e-3}, {omega: 1.0, eps_max: 1.0e-3}, {omega: 1.0, eps_max: 1.0e-3}]' \
  --set mesh.elements=4 --set 'ssm.orders=[3]' --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false
test ! -e "$work/bad/amplitude_curve_0.csv"

small=(--set mesh.elements=4 --set 'ssm.orders=[3]' --set ssm.validation.frequencies=0 --set ssm.validation.free_decay=false --no-plots)
# Omega = 1.04 w1 lies between the O(3) response's folds at eps = 5e-4 (1.015 and 1.070 w1).
"$cli" ssm "$config" "${small[@]}" --set 'ssm.forcing.amplitude_curves=[{omega: 1.04, eps_max: 1.0e-3}]' --out "$work/run" 2> "$work/run.log"
python3 - "$work" <<'PY'
import csv, json, sys
work = sys.argv[1]
d = json.load(open(f"{work}/run/results.json"))
curves = d["amplitude_curves"]
assert len(curves) == 1, curves
c = curves[0]
assert c["order"] == 3 and c["curve"] == 0 and abs(c["omega_ratio"] - 1.04) < 1e-14 and c["eps_max"] == 1.0e-3, c
pts = c["points"]
assert pts[0]["eps"] == 0 and pts[0]["amplitude"] == 0, pts[0]
assert abs(max(p["eps"] for p in pts) - 1.0e-3) <= 1e-15, max(p["eps"] for p in pts)
assert all(0 <= p["eps"] <= 1.0e-3 for p in pts)
rows = list(csv.DictReader(open(f"{work}/run/amplitude_curve_0.csv")))
assert len(rows) == len(pts), (len(rows), len(pts))
assert all(abs(float(r["eps"]) - p["eps"]) <= 1e-11 * p["eps"] for r, p in zip(rows, pts))  # 12 digits
# At the study's eps (5e-4 <= eps_max) the curve's fixed points are the Omega-response's at this Omega: each amplitude
# between the amplitudes of an FRC segment bracketing Omega (the segments are short: within their chord).
omega = c["omega_rad_s"]
frc = d["frc"]
# Three-valued there: stable, unstable, stable by amplitude. Up to eps_max = 1e-3 the lower branch does not fold yet;
# the upper and middle ones (seeded from the FRC's points) meet at a fold below the study's eps.
assert len(c["at_study_eps"]) == 3 and not c["warnings"], c["warnings"]
assert [p["stable"] for p in sorted(c["at_study_eps"], key=lambda p: p["amplitude"])] == [True, False, True], c["at_study_eps"]
folds = [b["eps"] for b in c["bifurcations"] if b["type"] == "fold"]
assert folds and min(folds) < 5.0e-4, folds
for p in c["at_study_eps"]:
    assert p["eps"] == 5.0e-4, p
    ok = False
    for a, b in zip(frc, frc[1:]):
        if a["branch"] == b["branch"] and (a["omega_rad_s"] - omega) * (b["omega_rad_s"] - omega) <= 0:
            lo, hi = sorted((a["amplitude"], b["amplitude"]))
            ok |= lo - 1e-9 * hi <= p["amplitude"] <= hi + 1e-9 * hi
    assert ok, (p["amplitude"], omega)
print("ssm amplitude curves: ok")
PY

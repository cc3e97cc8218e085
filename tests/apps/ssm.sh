#!/usr/bin/env bash
# End-to-end: `ssmkit ssm` on the shipped SSMTool beam (10 elements, orders 3, 5, 7, forced
# response near the first mode): results.json has every documented key, the invariance residual
# falls with the order, the backbone starts at the linear frequency and damping, and the full
# model (CVODE, started on the ROM's orbit) reproduces the ROM's forced amplitudes within 1 %
# where the SSM is trusted; CSV, PNG and VTU are written; bad input is a clear error.
#   bash tests/apps/ssm.sh path/to/ssmkit WORKDIR
source "$(dirname "${BASH_SOURCE[0]}")/preamble.bash"  # $cli, an empty $work, $root, $python
"$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --out "$work/beam" 2> "$work/beam.log"
python3 - "$work" <<'PY'
import csv, json, math, os, sys
work = sys.argv[1]
r = json.load(open(f"{work}/beam/results.json"))
for key in ("dof", "eigenvalues", "spectral_quotient", "master_modes", "order", "resonances", "timings", "factorizations",
            "solves", "peak_rss_mb", "invariance_residual", "backbone", "frc", "validation"):
    assert key in r, key
assert r["dof"] == 30 and r["order"] == 7, (r["dof"], r["order"])
assert len(r["timings"]["per_order"]) == 7
# Conjugate symmetry: order k has k + 1 multi-indices, floor(k/2) + 1 of them solved.
for o in r["timings"]["per_order"][1:]:
    assert o["solved"] == o["order"] // 2 + 1, o
    assert o["max_backward_error"] < 1e-10, o
# The invariance residual falls with the order at each sampled amplitude inside the trusted domain.
res = {}
for x in r["invariance_residual"]:
    res.setdefault(x["rho"], {})[x["order"]] = x["relative_residual"]
small = min(res)
assert res[small][5] < res[small][3] / 5 and res[small][7] < res[small][5] / 5, res[small]
# Backbone: at zero amplitude the linear frequency and modal damping zeta = beta w / 2.
ev = r["eigenvalues"][0]
w1 = math.hypot(ev["re"], ev["im"])
b0 = r["backbone"][0]
assert abs(b0["frequency_rad_s"] - ev["im"]) < 1e-9 * w1, b0
zeta = -ev["re"] / w1
assert abs(b0["damping"] - zeta / math.sqrt(1 - zeta ** 2)) < 1e-9, (b0, zeta)
# The forced response covers the range and peaks near w1 (hardening: the peak above w1).
om = [p["omega_rad_s"] for p in r["frc"]]
assert min(om) <= 0.9 * w1 * (1 + 1e-9) and max(om) >= 1.1 * w1 * (1 - 1e-9), (min(om), max(om))
peak = max(r["frc"], key=lambda p: p["amplitude"] if p["stable"] else 0)
assert w1 < peak["omega_rad_s"] < 1.05 * w1, peak
# Full model: forced steady states within 1 % of the ROM where the SSM is trusted.
checks = r["validation"]["forced_steady_states"]
assert len(checks) >= 2, checks
for c in checks:
    assert c["integrator_success"], c
    if c["inside_trusted_domain"]:
        assert c["relative_error"] < 0.01, c
assert any(c["inside_trusted_domain"] for c in checks)
assert r["validation"]["free_decay"]["relative_rms_error"] < 0.01, r["validation"]["free_decay"]
# Files.
for f in ("backbone.csv", "frc.csv", "validation.csv", "free_decay.csv", "invariance_residual.csv", "ssm.vtu"):
    assert os.path.getsize(f"{work}/beam/{f}") > 0, f
rows = list(csv.DictReader(open(f"{work}/beam/validation.csv")))
assert len(rows) == len(checks)
assert not [f for f in os.listdir(f"{work}/beam") if f.endswith(".tmp")]
PY
# PNGs when matplotlib is there (the plot script is tested on its own in plot_ssm.sh).
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  test -s "$work/beam/backbone.png" && test -s "$work/beam/frc.png"
fi
# Bad input: a clear error naming the key, before any computation.
if "$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set ssm.master_modes=[0] --out "$work/bad" 2> "$work/bad.log"; then
  echo "master mode 0 accepted" >&2; exit 1
fi
grep -q "ssm.master_modes" "$work/bad.log"
if "$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set ssm.forcing.omega_range=[1.1,0.9] --out "$work/bad" 2> "$work/bad.log"; then
  echo "an empty Omega range accepted" >&2; exit 1
fi
grep -q "omega_range" "$work/bad.log"
if "$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set ssm.output=nowhere --out "$work/bad" 2> "$work/bad.log"; then
  echo "an unknown output accepted" >&2; exit 1
fi
grep -q "tip_w" "$work/bad.log"
# solver.backend: the same SSM on MUMPS (complex symmetric LDL^T of the strain-form augmented
# matrices) as on UMFPACK: the backbone agrees to rounding (both solves are backward stable and the
# beam's bordered systems are well conditioned: 1e-9 relative leaves three orders of room).
if "$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set solver.backend=mumps --set ssm.validation.frequencies=0 \
     --set ssm.validation.free_decay=false --out "$work/mumps" 2> "$work/mumps.log"; then
  python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
a = json.load(open(f"{work}/beam/results.json"))
b = json.load(open(f"{work}/mumps/results.json"))
assert a["solver"]["backend"] == "automatic" and b["solver"]["backend"] == "mumps", (a["solver"], b["solver"])
# The strain form's augmented solves are LUs: automatic is UMFPACK there (no probe at this size),
# and mumps by name puts every shift on MUMPS.
assert set(a["solver"]["shifts_by_backend"]) == {"umfpack"} and a["solver"]["auto_probes"] == [], a["solver"]
assert set(b["solver"]["shifts_by_backend"]) == {"mumps"} and b["solver"]["auto_probes"] == [], b["solver"]
assert len(a["backbone"]) == len(b["backbone"]) > 0
for p, q in zip(a["backbone"], b["backbone"]):
    for key in ("frequency_rad_s", "damping"):
        assert abs(p[key] - q[key]) <= 1e-9 * abs(p[key]), (key, p, q)
PY
else
  grep -q "configured without MUMPS" "$work/mumps.log" || { cat "$work/mumps.log" >&2; exit 1; }
  echo "ssm end-to-end: this build has no MUMPS, solver.backend=mumps is refused as it should be"
fi
if "$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set solver.backend=petsc --out "$work/bad" 2> "$work/bad.log"; then
  echo "an unknown solver backend accepted" >&2; exit 1
fi
grep -q "solver.backend" "$work/bad.log"
# A key given twice in one mapping names both lines (a YAML reader would silently keep one).
cp "$root/data/configs/ssmtool-vonkarman-beam.yaml" "$work/twice.yaml"
first=$(grep -n '^mesh:' "$work/twice.yaml" | cut -d: -f1)
printf 'mesh:\n  elements: 5\n' >> "$work/twice.yaml"
again=$(grep -n '^mesh:' "$work/twice.yaml" | tail -1 | cut -d: -f1)
if "$cli" ssm "$work/twice.yaml" --out "$work/bad" 2> "$work/bad.log"; then
  echo "a key given twice accepted" >&2; exit 1
fi
grep -q "twice.yaml:$again: mesh = .*lines $first and $again" "$work/bad.log" || { cat "$work/bad.log" >&2; exit 1; }
# The overrides reach both readers of the file, the model (mesh) and the ssm: section (orders,
# style; null removes the forcing).
"$cli" ssm "$root/data/configs/ssmtool-vonkarman-beam.yaml" --set mesh.elements=8 --set ssm.orders=[3] --set ssm.style=graph \
  --set ssm.forcing=null --set ssm.validation.free_decay=false --no-plots --out "$work/set" 2> "$work/set.log"
python3 - "$work" <<'PY'
import json, sys
r = json.load(open(f"{sys.argv[1]}/set/results.json"))
assert r["dof"] == 24 and r["orders"] == [3] and r["order"] == 3 and r["style"] == "graph", (r["dof"], r["orders"], r["style"])
assert r["overrides"] == ["mesh.elements=8", "ssm.orders=[3]", "ssm.style=graph", "ssm.forcing=null", "ssm.validation.free_decay=false"], r["overrides"]
assert not r["frc"], "forcing=null still computed a forced response"
PY
echo "ssm end-to-end: ok"

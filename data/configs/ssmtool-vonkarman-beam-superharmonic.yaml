# The superharmonic 1:3 resonance of SSMTool's vonKarmanBeam (the model of data/configs/ssmtool-vonkarman-beam.yaml,
# 10 elements, 30 free DOF; omega_1 = 5.16806 rad/s): the uniform load eps x 1 N/m cos(Omega t) with Omega near omega_1 / 3.
# eps = 0.025: the linear response at omega_1 / 3 has a 0.6 mm tip amplitude (0.6 x the thickness); its cube drives the
# first mode at 3 Omega (the eps^3 term of R), and the eps^2 term q u conj(u) moves the peak by ~0.2 % (several
# half-widths of the peak, zeta_1 = 3.7e-4): clearly nonlinear, while the tip's superharmonic stays well inside the
# SSM's trusted domain (the run prints the invariance residual at the peak). The SSM is expanded over the load's phase
# variables u = eps e^{i Omega t}, conj u to degree order_in_eps (docs/ARCHITECTURE.md, "Beyond O(eps)"): degree 5,
# because the eps^4 terms (q u^2 conj(u)^2, ...) still move the peak: at the peak the harmonic is 1.2e-4 off a converged
# full-model orbit with degree 5 and 5.9e-3 with degree 3 (tests/apps/ssm_superharmonic.sh checks that it falls).
#
# Run:  ./ssmkit ssm data/configs/ssmtool-vonkarman-beam-superharmonic.yaml --out out/beam-superharmonic
# Writes superharmonic.csv (Omega, harmonic 3 of tip_w, max |tip_w|, |q|, stability), superharmonic_validation.csv
# (converged full-model orbits by shooting near the peak, their defect) and results.json's superharmonic keys.
element: von_karman_beam
geometry: {length: 1.0, width: 1.0, thickness: 1.0e-3}
material: {youngs_modulus: 70.0e9, poisson_ratio: 0.3, density: 2700.0}
mesh: {elements: 10}
boundary: cantilever
damping: {type: rayleigh, alpha: 0.0, beta: 1.4285714285714286e-4}
actuators:
  - {name: body_force, type: uniform, magnitude: 1.0}
outputs:
  - {name: tip_w, x: 1.0, direction: w}
ssm:
  master_modes: [1]
  orders: [5]
  style: normal_form
  output: tip_w
  forcing:
    load: body_force
    eps: 0.025
    harmonic: 1
    omega_range: [0.3317, 0.3367]
    superharmonic: {k: 3, order_in_eps: 5}
  validation: {frequencies: 3, free_decay: false}

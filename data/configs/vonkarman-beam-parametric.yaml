# Principal parametric resonance of the von Karman cantilever of ssmtool-vonkarman-beam.yaml (aluminium strip
# L = 1 m, h = 1 mm, b = 1 m, C = beta K) under a periodic axial end load P(t) = eps cos(Omega t) N: its geometric
# stiffness eps cos(Omega t) K_G (K_G = the force tangent's part linear in the static state of a unit axial tip load)
# modulates the bending stiffness, and near Omega = 2 omega_1 the straight beam loses stability inside a tongue of
# the (Omega, eps) plane. The tongue's tip is eps_min = 4 omega_d zeta omega / (phi^T K_G phi) ~ 0.023 N here; eps =
# 0.07 N is three times it.
#   Run: ./ssmkit ssm data/configs/vonkarman-beam-parametric.yaml --out out/beam-parametric
#   results.json "parametric": the tongue (ROM and closed form), the branches per order with stability, the
#   full-model checks (the trivial orbit's Floquet multipliers, shooting orbits on the non-trivial branches).
element: von_karman_beam
geometry: {length: 1.0, width: 1.0, thickness: 1.0e-3}
material: {youngs_modulus: 70.0e9, poisson_ratio: 0.3, density: 2700.0}
mesh: {elements: 10}
boundary: cantilever
damping: {type: rayleigh, alpha: 0.0, beta: 1.4285714285714286e-4}
actuators:
  - {name: tip_axial, type: point, x: 1.0, direction: u, magnitude: 1.0}
outputs:
  - {name: tip_w, x: 1.0, direction: w}
ssm:
  master_modes: [1]
  orders: [3, 5]
  style: normal_form
  output: tip_w
  forcing:
    type: parametric
    parametric: {axial_load: tip_axial}
    eps: 0.07
    omega_range: [0.98, 1.02]
  validation: {frequencies: 2, free_decay: false}

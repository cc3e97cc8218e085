# SSMTool's vonKarmanPlate example (Jain & Haller, Nonlinear Dyn. 2022; SSMTool examples/vonKarmanPlate):
# a 1 m x 1 m x 10 mm aluminium plate, E = 70 GPa, nu = 0.33, rho = 2700 kg/m^3, simply supported
# with immovable edges (u = v = w = 0 on the whole boundary, rotations free), Rayleigh damping
# C = 1 M + 4e-6 K, uniform transverse load, 10 x 10 mesh (200 triangles, 606 free DOF), output
# = transverse displacement at the centre.
# Element: SSMTool's own, YetAnotherFEcode's TriShellElement (element_variant: yafec_trishell,
# fem/include/ssmkit/fem/yafec_shell_triangle.hpp): Felippa-template (Allman) membrane, Allman's
# hybrid cubic bending, HRZ-lumped mass, uniform load A/3 per node, on SSMTool's mesh (falling
# diagonal, the same node order). First five frequencies 306.689, 763.594, 767.750, 1218.769,
# 1531.145 rad/s as SSMTool prints them (tests/fem/yafec_shell_triangle_test.cpp); von Kármán
# strain as TriShellElement's, including its extra u_x u_y + v_x v_y shear term (element header).
# element_variant: consistent is ssmkit's own flat shell (Allman + DKT, consistent mass and load,
# fem/include/ssmkit/fem/shell_triangle.hpp): 305.95, 761.83, 762.98 rad/s on this mesh.
#
# Run:       ./ssmkit modes data/configs/ssmtool-vonkarman-plate.yaml --out out/plate
# Any size:  --set mesh.nx=130 --set mesh.ny=130   (about 10^5 free DOF: 6 per node)
# Overrides: --set KEY.PATH=VALUE for any key below, e.g. --set boundary=clamped
# Keys (every one is checked; unknown keys are errors):
#   element   von_karman_beam | von_karman_plate
#   element_variant  (plate) consistent (default) | yafec_trishell
#   geometry  length_x, length_y, thickness (m, > 0)
#   material  youngs_modulus (Pa), poisson_ratio (-1..0.5), density (kg/m^3)
#   mesh      nx, ny (cells per side, >= 1, each cell split into 2 triangles), diagonal falling | rising | alternating
#   boundary  simply-supported (u, v, w fixed on the edges) | clamped (all 6 DOF) | free
#   damping   type rayleigh | none; C = alpha M + beta K
#   actuators list of {type: uniform, magnitude (N/m^2)} or {type: point, x, y, direction (u|v|w|thx|thy|thz), magnitude}
#   outputs   list of {x, y, direction, name}: the DOF of the node at (x, y)
element: von_karman_plate
element_variant: yafec_trishell
geometry: {length_x: 1.0, length_y: 1.0, thickness: 0.01}
material: {youngs_modulus: 70.0e9, poisson_ratio: 0.33, density: 2700.0}
mesh: {nx: 10, ny: 10, diagonal: falling}
boundary: simply-supported
damping: {type: rayleigh, alpha: 1.0, beta: 4.0e-6}
actuators:
  - {name: uniform_pressure, type: uniform, magnitude: 1.0}
outputs:
  - {name: centre_w, x: 0.5, y: 0.5, direction: w}
# The `ssmkit ssm` section (apps/ssmkit/ssm_config.hpp documents every key). SSMTool's example:
# first pair, uniform load, Omega in [0.9, 1.1] w_1, output centre w, orders 3, 5, 7. The load
# amplitude eps = 20 N/m^2 is ours (SSMTool's is not recorded here): the peak response is 2.7 mm
# = 0.27 h, nonlinear and inside the domain where the O(7) invariance residual is below 1e-2.
#   Run:     ./ssmkit ssm data/configs/ssmtool-vonkarman-plate.yaml --out out/plate-ssm
#   4-D SSM of the first two pairs: --set ssm.master_modes=[1,2]
ssm:
  master_modes: [1]
  orders: [3, 5, 7]
  style: normal_form
  output: centre_w
  forcing: {load: uniform_pressure, eps: 20.0, harmonic: 1, omega_range: [0.9, 1.1]}
  validation: {frequencies: 3, periods: 10, free_decay: true}

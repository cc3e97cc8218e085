# SSMTool's vonKarmanPlate example (Jain & Haller, Nonlinear Dyn. 2022; SSMTool examples/vonKarmanPlate):
# a 1 m x 1 m x 10 mm aluminium plate, E = 70 GPa, nu = 0.33, rho = 2700 kg/m^3, simply supported
# with immovable edges (u = v = w = 0 on the whole boundary, rotations free), Rayleigh damping
# C = 1 M + 4e-6 K, uniform transverse load, 10 x 10 mesh (200 triangles, 606 free DOF), output
# = transverse displacement at the centre. Element: flat shell triangle (Allman membrane with
# drilling, DKT bending, von Kármán coupling; fem/include/ssmkit/fem/shell_triangle.hpp).
#
# Run:       ./ssmkit modes data/configs/ssmtool-vonkarman-plate.yaml --out out/plate
# Any size:  --set mesh.nx=130 --set mesh.ny=130   (about 10^5 free DOF: 6 per node)
# Overrides: --set KEY.PATH=VALUE for any key below, e.g. --set boundary=clamped
# Keys (every one is checked; unknown keys are errors):
#   element   von_karman_beam | von_karman_plate
#   geometry  length_x, length_y, thickness (m, > 0)
#   material  youngs_modulus (Pa), poisson_ratio (-1..0.5), density (kg/m^3)
#   mesh      nx, ny (cells per side, >= 1, each cell split into 2 triangles), diagonal falling | rising | alternating
#   boundary  simply-supported (u, v, w fixed on the edges) | clamped (all 6 DOF) | free
#   damping   type rayleigh | none; C = alpha M + beta K
#   actuators list of {type: uniform, magnitude (N/m^2)} or {type: point, x, y, direction (u|v|w|thx|thy|thz), magnitude}
#   outputs   list of {x, y, direction, name}: the DOF of the node at (x, y)
element: von_karman_plate
geometry: {length_x: 1.0, length_y: 1.0, thickness: 0.01}
material: {youngs_modulus: 70.0e9, poisson_ratio: 0.33, density: 2700.0}
mesh: {nx: 10, ny: 10, diagonal: falling}
boundary: simply-supported
damping: {type: rayleigh, alpha: 1.0, beta: 4.0e-6}
actuators:
  - {name: uniform_pressure, type: uniform, magnitude: 1.0}
outputs:
  - {name: centre_w, x: 0.5, y: 0.5, direction: w}

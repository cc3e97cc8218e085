# The 10^6-DOF stretch case of quadratic tetrahedra meshed by Gmsh from geometry (issue: 3-D solids,
# item 4): a clamped-clamped silicon nanostring, 1 mm long, 0.6 um x 0.4 um in section (SI units;
# E = 160 GPa, nu = 0.22, rho = 2330 kg/m^3, Rayleigh C = alpha M with alpha = 40 1/s, about 0.1 % damping
# of its first mode), both end faces clamped in all components. mems-string-tet10.geo makes the box into
# nx x 3 x 2 structured cells of six tetrahedra each (Gmsh transfinite meshing), order 2: tet10.
# At nx = 4800 (the default): 336,035 nodes, 1,007,895 free DOF; the cross-section is coarse on purpose
# (a slender solid's LDL^T fill grows with its section's DOF), and the cells are near cubes (0.21 x 0.2 x 0.2 um).
# The 2-D SSM of the first bending mode (in z, the thinner side) to O(5).
#
# Run (MUMPS on 2 ranks): mpirun -np 2 --oversubscribe --bind-to none build/benchmarks/bench_ssm_large --case mems3d --order 5 --backend mumps
# Small (the test's size): --set 'mesh.parameters={nx: 40}'   (8,295 DOF; first frequency 21,503 rad/s, 0.44 % above
#   Euler-Bernoulli's clamped-clamped 21,409 rad/s). At nx = 480 (100,695 DOF) bench_ssm_large --cells 480 takes 32 s.
# The string is slender (L/t = 2500): cond(K) ~ 1e14, so its slow frequencies carry ~1e-4 of rounding (a change of
# quadrature rule that leaves every element matrix the same to 1e-14 moves w_1 by 2e-4), and MUMPS's rcond
# estimate of K is ~1e-15 from 200,000 DOF on (below the default min_rcond; bench_ssm_large --min-rcond 0).
# Not yet run at its full size: the SSM's quadrature-point storage and rank 0's share make ~27 GB at
# 1,007,895 DOF, more than this 24 GB machine (docs/BENCHMARKS.md).
element: solid
mesh: {file: mems-string-tet10.geo, order: 2, parameters: {nx: 4800}}
geometry: {thickness: 0.4e-6}
material: {youngs_modulus: 160.0e9, poisson_ratio: 0.22, density: 2330.0}
dirichlet:
  - {group: clamp_left, components: [u, v, w]}
  - {group: clamp_right, components: [u, v, w]}
damping: {type: rayleigh, alpha: 40.0, beta: 0.0}
actuators:
  - {name: midspan_force, type: point, x: 0.5e-3, y: 0.3e-6, z: 0.2e-6, direction: w, magnitude: 1.0e-9}
outputs:
  - {name: midspan_w, x: 0.5e-3, y: 0.3e-6, z: 0.2e-6, direction: w}
ssm:
  master_modes: [1]
  orders: [3, 5]
  style: normal_form
  output: midspan_w
  validation: {frequencies: 0, periods: 10, free_decay: false}

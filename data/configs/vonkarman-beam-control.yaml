# The main job of ssmkit (`ssmkit run` embeds this file; `ssmkit control FILE` reads it):
# periodic tracking control of SSMTool's von Karman cantilever (ssmtool-vonkarman-beam.yaml: an
# aluminium strip L = 1 m, h = 1 mm, C = beta K) at 3334 elements = 10^4 free DOF, through a
# transverse point force at the tip. The law reads the tip displacement and velocity; the tip
# displacement tracks z*(t) = A cos(Omega t), Omega near the first resonance, for a sweep of A.
# The beam's nonlinearity shows first as damping (the Rayleigh beta K damps the slaved membrane
# motion): at 60 elements the linear-ROM design errs 0.4 % at A = 0.5 mm, 3.3 % at 2 mm, 9.6 % at
# 4 mm and 21 % at 8 mm on the full model; the order-5 SSM's invariance residual stays below 1e-2
# up to about 3.4 mm (ssmkit ssm on ssmtool-vonkarman-beam.yaml).
# Each A is designed twice, on the SSM ROM and on the linear modal ROM of the same dimension,
# and each design is checked on the full model in closed loop from rest.
#   Run:        ./ssmkit run --out out/control          (this file, embedded)
#               ./ssmkit control data/configs/vonkarman-beam-control.yaml --out out/control
#   Small:      --set mesh.elements=60                   (seconds)
#   Overrides:  --set control.reference.amplitudes=[0.002,0.004] --set control.ssm_order=7
# The model keys are those of ssmtool-vonkarman-beam.yaml (fem/model_config.hpp); the control:
# keys are documented in apps/ssmkit/control_config.hpp and below.
element: von_karman_beam
geometry: {length: 1.0, width: 1.0, thickness: 1.0e-3}
material: {youngs_modulus: 70.0e9, poisson_ratio: 0.3, density: 2700.0}
mesh: {elements: 3334}
boundary: cantilever
damping: {type: rayleigh, alpha: 0.0, beta: 1.4285714285714286e-4}
actuators:
  - {name: tip_force, type: point, x: 1.0, direction: w, magnitude: 1.0}   # u in N at the tip, transverse
outputs:
  - {name: tip_w, x: 1.0, direction: w}                                    # tip transverse displacement (m)
control:
  actuator: tip_force              # the law's input u acts through this actuator's load vector
  feedback_displacements: [tip_w]  # y0 = tip displacement ...
  feedback_velocities: [tip_w]     # ... y1 = tip velocity (collocated with the force: damping)
  tracked: tip_w                   # tracks z*(t) = A cos(Omega t)
  master_modes: [1]                # the 2-D slow SSM of the first bending mode
  ssm_order: 7                     # autonomous SSM order (its invariance residual < 1 % up to ~6 mm of tip amplitude)
  parametric_order: 3              # O(eps) part, orders in p
  modes: 10
  threads: 0
  damping_ratio: 0.05              # velocity gain by the modal formula: 5 % closed-loop damping of mode 1 (fixed)
  law:
    frequency: 0                   # 0: the reference's
    taylor_order: 1                # u = D(phi) + D_0(phi) y0 + D_1(phi) y1 ...
    harmonics: [0, 1]              # ... each D a Fourier series over {1, cos phi, sin phi}
    fit_gains: false               # fit the feedforward (y^0) terms and the orbit only
    gain_regularization: 0.01
  reference:
    frequency: 1.0                 # Omega = 1.0 w_1
    amplitudes: [0.001, 0.003, 0.006]   # m at the tip: small (linear) to large (the damping grows 7x by 6 mm); the SSM's reach ends near 6 mm
  fit:
    steps_per_period: 200
    periodicity_weight: 1000        # the orbit closes to < 1e-6 of A (weight 10 left 1.3e-6 at 6 mm: a failed fit)
    effort_bound: 0                # N; 0: no bound on the peak force
    effort_weight: 10
    max_iterations: 100
  check:
    periods: 20                    # from rest; at 5 % damping the transient is e^-5.3 (0.5 %) of the start when measuring begins
    measure_periods: 3
    samples_per_period: 64
    relative_tolerance: 1.0e-6     # with displacement_scale = A: tightening 10x moves the tip by ~5e-5 of A
    divergence_bound: 1.0          # m at the tip

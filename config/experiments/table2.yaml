# The paper's Table 2 set-up in simulation. `splitloop table2` runs this
# scenario for every reference (step, sin, spline) and placement (local;
# central at T_max 0 and 12 ms; split at 30 ms), over 5 seeds.
# Every key and its default: docs/scenarios.md.
name: table2

robot:
  urdf: ../robots/smart3s2_planar.urdf   # the identified model (controller's)
  start: on_reference                    # the arm placed on its reference at t = 0

plant:                       # the true robot
  integrator: euler          # semi-implicit Euler at 0.1 ms (the report checks it against RK4)
  substep_ms: 0.1
  quantisation_rad: 5.99e-6  # resolver: 2^20 counts per joint revolution (assumed)
  quantisation_offset: random  # the grid's sub-count offset is drawn from the seed
  actuator_lag_ms: 0.5       # drive current loop, first order (assumed)

uncertainty:                 # true plant vs identified model
  mass_pct: [8, -5, 12]
  com_pct: -5
  inertia_pct: 10
  viscous_pct: -15
  coulomb_pct: 20
  stribeck_ratio: 1.3        # breakaway friction the identified model lacks
  stribeck_velocity: 0.05    # rad/s
  sign_smoothing: 0.01       # rad/s, the plant's Coulomb sign

controller:
  law: sosm
  beta: 10                   # 1/s, not in the paper: our choice (docs/controller.md)
  alpha_star: 0.9            # Table 1
  w_max: [230, 1330, 10220]  # Table 1, rad/s^3
  form: compensated          # docs/design.md; `paper` is the published form
  sign_smoothing: 0          # the controller's Coulomb sign: exact, as in the paper
  friction_on_rc: false

estimator:
  type: filtered_difference
  cutoff_hz: 200

placement: split

safety:                      # the RC's guard (docs/safety.md)
  watchdog: age              # the paper's: a command older than stale_ms trips (pinned: Table 2
  stale_ms: 50               # stays as published; `model` judges the arm instead)
  trip_on_limits: false      # Table 2 measures the controllers: limit violations are only
                             # counted (central's chatter at 12 ms exceeds joint 3's velocity
                             # limit; a guarded cell would stop there: see the report)

timing:
  control_hz: 1000           # RC and MC, networked placements
  rc_exec_ms: 0.1
  mc_phase_ms: 0.5
  mc_exec_ms: 0.2
  local_hz: 500              # the paper's standard structure
  local_exec_ms: 1.0

network:
  base_latency_ms: 0.1
  t_max_ms: 30               # uniform delay in [0, T_max] on top of the base latency

reference:
  type: sin                  # paper values per type; sin frequency 0.25 Hz (our choice)

duration_s: 12
settling_s: 2
seed: 1

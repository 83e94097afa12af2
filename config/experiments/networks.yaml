# The base of `splitloop networks` (docs/networks.md, "The study"): the
# paper's arm and sinusoid, as in split_sin_30ms.yaml, with no network of its
# own: each case takes a profile from config/networks/ (and bursts of loss
# laid over it), a placement, a watchdog and a number of MCs.
name: networks
robot:
  urdf: ../robots/smart3s2_planar.urdf
plant:
  quantisation_rad: 5.99e-6
  actuator_lag_ms: 0.5
uncertainty:
  mass_pct: [8, -5, 12]
  com_pct: -5
  inertia_pct: 10
  viscous_pct: -15
  coulomb_pct: 20
  stribeck_ratio: 1.3
  stribeck_velocity: 0.05
controller:
  law: sosm
  beta: 10
placement: split
reference:
  type: sin
duration_s: 10
settling_s: 2
seed: 1

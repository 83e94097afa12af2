# The paper's claim in one run: the split controller (LW on the RC, H on the
# MC) tracking the sinusoid under uniform jitter up to 30 ms each way.
# `splitloop run` runs it in virtual time; `splitloop loopback` for real.
name: split_sin_30ms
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
network:
  t_max_ms: 30
reference:
  type: sin
duration_s: 10
settling_s: 2
seed: 1

# The paper's second column: the whole controller on the MC, jitter up to
# 12 ms. Compare with split_sin_30ms.yaml: discretisation chatter.
name: central_step_12ms
robot:
  urdf: ../robots/smart3s2_planar.urdf
uncertainty:
  mass_pct: [8, -5, 12]
  inertia_pct: 10
  viscous_pct: -15
  coulomb_pct: 20
  stribeck_ratio: 1.3
  stribeck_velocity: 0.05
placement: central
network:
  t_max_ms: 12
reference:
  type: step
duration_s: 6
settling_s: 1.5

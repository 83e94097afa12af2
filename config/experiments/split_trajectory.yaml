# The split controller tracking a trajectory through waypoints read from a
# file (reference.type: trajectory; docs/scenarios.md): a C2 cubic spline
# through each waypoint at its time, at rest at both ends, refused before the
# run if it would need more than reference.limits.
name: split_trajectory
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
controller:
  law: sosm
  beta: 10
placement: split
network:
  t_max_ms: 30
reference:
  type: trajectory
  file: waypoints/pick_place.csv   # relative to this file
  limits:                          # rad/s, rad/s^2, rad/s^3 per joint (velocity default: the URDF's)
    acceleration: [4, 4, 6]
    jerk: [40, 40, 60]
duration_s: 9
settling_s: 0.5
seed: 1

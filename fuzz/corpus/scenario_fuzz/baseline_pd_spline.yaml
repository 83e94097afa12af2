# A baseline: computed-torque PD in the paper's standard structure (local,
# 500 Hz) on the spline, smoothed corners. Swap controller.law for smc or
# super_twisting to compare the laws on the same plant.
name: baseline_pd_spline
robot:
  urdf: ../robots/smart3s2_planar.urdf
uncertainty:
  mass_pct: 10
  viscous_pct: -15
  coulomb_pct: 20
controller:
  law: pd
  pd:
    kp: 900
    kd: 60
placement: local
reference:
  type: spline
  smooth_s: 0.1
duration_s: 12

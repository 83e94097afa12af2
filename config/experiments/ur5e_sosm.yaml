# W_max written by `splitloop tune config/experiments/ur5e_true_plant.yaml --set name=ur5e_sosm --set robot.urdf=config/robots/ur5e_identified.urdf --set plant.urdf=config/robots/ur5e.urdf --set placement=split --set network.t_max_ms=30 --set controller.friction_on_rc=true --model-error-pct 5` (docs/controller.md, "Choosing W_max").
# Margin per joint over the sufficient bound: 2.00, 2.00, 2.00, 2.00, 2.00, 2.00
name: ur5e_sosm
robot:
  urdf: ../robots/ur5e_identified.urdf
  start: on_reference
plant:
  quantisation_rad: 5.99e-6
  actuator_lag_ms: 0.5
  urdf: ../robots/ur5e.urdf
uncertainty:
  random_parameter_pct: 30
  seed: 1
  viscous_add: [4.0, 4.0, 3.0, 0.3, 0.2, 0.005]
  coulomb_add: [6.0, 6.0, 4.0, 0.4, 0.2, 0.01]
  stribeck_ratio: 1.3
  stribeck_velocity: 0.05
controller:
  law: sosm
  friction_on_rc: true
  w_max: [531.4, 328.9, 1156, 3838, 4464, 4420]
  beta: 10
  alpha_star: 0.9
  tuned_for: sin reference, split placement (digest bea41c9df1ba043b)
placement: split
timing:
  local_hz: 1000
  local_exec_ms: 0.1
reference:
  type: sin
  base_deg: [0, -60, 60, -90, -90, 0]
  amplitude_deg: [30, 20, 30, 30, 30, 30]
duration_s: 10
settling_s: 1
seed: 1
network:
  t_max_ms: 30

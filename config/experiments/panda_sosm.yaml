# W_max written by `splitloop tune config/experiments/panda_true_plant.yaml --set name=panda_sosm --set robot.urdf=config/robots/panda_identified.urdf --set plant.urdf=config/robots/panda.urdf --set placement=split --set network.t_max_ms=30 --set controller.friction_on_rc=true --model-error-pct 5` (docs/controller.md, "Choosing W_max").
# Margin per joint over the sufficient bound: 2.00, 2.00, 2.00, 2.00, 2.00, 2.00, 2.00
name: panda_sosm
robot:
  urdf: ../robots/panda_identified.urdf
  start: on_reference
plant:
  quantisation_rad: 5.99e-6
  actuator_lag_ms: 0.5
  urdf: ../robots/panda.urdf
uncertainty:
  random_parameter_pct: 30
  seed: 1
  viscous_add: [2.0, 2.0, 1.5, 1.5, 0.8, 0.8, 0.3]
  coulomb_add: [0.6, 0.6, 0.5, 0.5, 0.3, 0.3, 0.1]
  stribeck_ratio: 1.3
  stribeck_velocity: 0.05
controller:
  law: sosm
  friction_on_rc: true
  w_max: [772.6, 283.6, 1114, 754.8, 2909, 2963, 5299]
  beta: 10
  alpha_star: 0.9
  tuned_for: sin reference, split placement (digest ca90d49ee12f3fa9)
placement: split
timing:
  local_hz: 1000
  local_exec_ms: 0.1
reference:
  type: sin
  base_deg: [0, 0, 0, -90, 0, 90, 0]
  amplitude_deg: [30, 20, 30, 20, 30, 20, 30]
duration_s: 10
settling_s: 1
seed: 1
network:
  t_max_ms: 30

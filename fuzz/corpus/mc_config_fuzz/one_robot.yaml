bind: 127.0.0.1:0
duration_s: 1
session_timeout_s: 5
realtime: {priority: 0, lock_memory: false}
robots:
  - id: 1
    count: 2
    key: robot.key
    scenario: scenario.yaml
    scenario_set: "network.t_max_ms=12;placement=central"
    log: true

bind: 127.0.0.1:0
duration_s: 1
session_timeout_s: 533333333333333333333333333
realtime: {priority: 0, lock_memory: false}
robots:
  - id: 1
    count: 2
    key: robot.key
    scenario: scenari;o.yaml
    scenario_set: "netwojk.t_max_ms=12;placeme.t=central"
    log: true

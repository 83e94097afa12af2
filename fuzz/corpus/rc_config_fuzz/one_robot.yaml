scenario: scenario.yaml
robot_id: 1
mc: 127.0.0.1:47000
bind: 127.0.0.1:0
key: robot.key
out: rc
realtime: {priority: 0, cpu: -1, lock_memory: false}
handshake_timeout_s: 5
robots: 2
scenario_set: "network.t_max_ms=30"

bind: 127.0.0.1:0
realtime: &r {priority: *r}
robots:
  - {id: 1, key: none, scenario: split_sin_30ms.yaml}

bind: "[::1]:0"
address_file: mc.address
robots:
  - {id: 7, key: none, scenario: scenario.yaml}

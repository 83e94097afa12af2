scenario: split_sin_30ms.yaml
key: none
realtime: &r [*r]

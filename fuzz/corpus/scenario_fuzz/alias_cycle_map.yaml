robot:
  urdf: ../robots/smart3s2_planar.urdf
controller: &c {pd: *c}

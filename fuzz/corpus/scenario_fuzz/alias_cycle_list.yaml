robot:
  urdf: ../robots/smart3s2_planar.urdf
reference: &r [*r]

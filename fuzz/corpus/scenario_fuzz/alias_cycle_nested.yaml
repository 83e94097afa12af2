robot: {urdf: ../robots/smart3s2_planar.urdf}
extra: [&x [&y [*x, *y]]]

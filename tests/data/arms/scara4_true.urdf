<?xml version="1.0"?>
<!-- A 4-axis SCARA (the true arm: masses, inertias and friction 10-20 % off the model): shoulder and
     elbow about z, a prismatic quill along z (0.2 m stroke) and a light
     wrist about z. Written from scratch for the tests of joints in their own
     units and of an arm at rest (tests/process/first_hour_test.cpp,
     tests/experiment/prismatic_test.cpp). -->
<robot name="scara4_true">
  <link name="base">
    <inertial><origin xyz="0 0 0.2"/><mass value="15"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm1"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="150" velocity="3.0"/>
    <dynamics damping="2.3" friction="4.8"/>
  </joint>
  <link name="arm1">
    <inertial><origin xyz="0.175 0 0.03"/><mass value="6.72"/>
      <inertia ixx="0.0088" ixy="0" ixz="0" iyy="0.0616" iyz="0" izz="0.0616"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="arm1"/><child link="arm2"/>
    <origin xyz="0.35 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="80" velocity="4.0"/>
    <dynamics damping="1.416" friction="2.125"/>
  </joint>
  <link name="arm2">
    <inertial><origin xyz="0.15 0 0.02"/><mass value="4.4"/>
      <inertia ixx="0.0069" ixy="0" ixz="0" iyy="0.04025" iyz="0" izz="0.04025"/></inertial>
  </link>
  <joint name="quill" type="prismatic">
    <parent link="arm2"/><child link="spline"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0" effort="300" velocity="0.8"/>
    <dynamics damping="20.5" friction="14.04"/>
  </joint>
  <link name="spline">
    <inertial><origin xyz="0 0 -0.05"/><mass value="1.368"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.00036"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="spline"/><child link="tool"/>
    <origin xyz="0 0 -0.15"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="6" velocity="6.0"/>
    <dynamics damping="0.024" friction="0.0688"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0.01 0 -0.02"/><mass value="0.348"/>
      <inertia ixx="0.000224" ixy="0" ixz="0" iyy="0.000224" iyz="0" izz="0.000168"/></inertial>
  </link>
</robot>

<?xml version="1.0"?>
<!-- A 4-axis SCARA: shoulder and
     elbow about z, a prismatic quill along z (0.2 m stroke) and a light
     wrist about z. Written from scratch for the tests of joints in their own
     units and of an arm at rest (tests/process/first_hour_test.cpp,
     tests/experiment/prismatic_test.cpp). -->
<robot name="scara4">
  <link name="base">
    <inertial><origin xyz="0 0 0.2"/><mass value="15"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm1"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="150" velocity="3.0"/>
    <dynamics damping="2" friction="4"/>
  </joint>
  <link name="arm1">
    <inertial><origin xyz="0.175 0 0.03"/><mass value="6"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="0.07"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="arm1"/><child link="arm2"/>
    <origin xyz="0.35 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="80" velocity="4.0"/>
    <dynamics damping="1.2" friction="2.5"/>
  </joint>
  <link name="arm2">
    <inertial><origin xyz="0.15 0 0.02"/><mass value="4"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.035" iyz="0" izz="0.035"/></inertial>
  </link>
  <joint name="quill" type="prismatic">
    <parent link="arm2"/><child link="spline"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0" effort="300" velocity="0.8"/>
    <dynamics damping="25" friction="12"/>
  </joint>
  <link name="spline">
    <inertial><origin xyz="0 0 -0.05"/><mass value="1.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0004"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="spline"/><child link="tool"/>
    <origin xyz="0 0 -0.15"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="6" velocity="6.0"/>
    <dynamics damping="0.02" friction="0.08"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0.01 0 -0.02"/><mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00015"/></inertial>
  </link>
</robot>

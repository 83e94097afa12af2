<?xml version="1.0"?>
<!-- A 4-joint arm the project never shipped, written from scratch as a new
     user would (this is its "true" twin: every mass, inertia, centre of mass and
     friction 10-20 % off the model in newcomer4.urdf): shoulder yaw, shoulder pitch, elbow pitch and a light wrist
     pitch (its link 40x lighter than the upper arm), with friction on every
     joint. The documented flow's test (tests/apps/first_hour_test.cpp) takes
     it from this file to a tuned scenario run for real. -->
<robot name="newcomer4">
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="4"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="80" velocity="2.0"/>
    <dynamics damping="1.77" friction="2.3"/>
  </joint>
  <link name="turret">
    <inertial><origin xyz="0 0 0.088"/><mass value="3.92"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.017" iyz="0" izz="0.0102"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper_arm"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="120" velocity="1.8"/>
    <dynamics damping="1.7" friction="3.6"/>
  </joint>
  <link name="upper_arm">
    <inertial><origin xyz="0 0 0.18"/><mass value="3.52"/>
      <inertia ixx="0.0708" ixy="0" ixz="0" iyy="0.0708" iyz="0" izz="0.00944"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="2.4" effort="60" velocity="2.2"/>
    <dynamics damping="0.96" friction="1.008"/>
  </joint>
  <link name="forearm">
    <inertial><origin xyz="0 0 0.168"/><mass value="1.84"/>
      <inertia ixx="0.0129" ixy="0" ixz="0" iyy="0.0129" iyz="0" izz="0.00172"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="forearm"/><child link="hand"/>
    <origin xyz="0 0 0.32" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="8" velocity="3.0"/>
    <dynamics damping="0.041" friction="0.354"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 0.0425"/><mass value="0.12"/>
      <inertia ixx="0.000144" ixy="0" ixz="0" iyy="0.000144" iyz="0" izz="4.8e-05"/></inertial>
  </link>
</robot>

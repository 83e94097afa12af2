<?xml version="1.0"?>
<robot name="split_links">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="link1"><inertial><origin xyz="0.1 0 0.2"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2a"/><origin xyz="0 0 0.4" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="link2a"><inertial><origin xyz="0 0.1 0.1" rpy="0 0.2 0"/><mass value="1"/><inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.009"/></inertial></link>
  <joint name="weld" type="fixed"><parent link="link2a"/><child link="link2b"/><origin xyz="0 0 0.3" rpy="0 0 0.5"/></joint>
  <link name="link2b"><inertial><origin xyz="0.05 0 0.05"/><mass value="0.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/></inertial></link>
  <joint name="sensor_mount" type="fixed"><parent link="link2a"/><child link="sensor"/><origin xyz="0 -0.05 0" rpy="0 0.4 0"/></joint>
  <link name="sensor"><inertial><origin xyz="0 0 0.02"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial></link>
</robot>

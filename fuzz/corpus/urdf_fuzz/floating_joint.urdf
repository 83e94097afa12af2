<?xml version="1.0"?>
<robot name="floating">
  <link name="base"/>
  <joint name="free" type="floating"><parent link="base"/><child link="link1"/></joint>
  <link name="link1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>

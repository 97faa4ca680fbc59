<?xml version="1.0"?>
<robot name="t">
  <link name="base_link">
    <inertial><origin xyz="0.1 0 0.05"/><mass value="20"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1.5"/></inertial>
    <collision><origin xyz="0.4 0 -0.07"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="wl">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.03"/></geometry></collision>
  </link>
  <link name="wr">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.03"/></geometry></collision>
  </link>
  <joint name="left" type="continuous"><parent link="base_link"/><child link="wl"/><origin xyz="0 0.25 0"/><axis xyz="0 1 0"/></joint>
  <joint name="right" type="continuous"><parent link="base_link"/><child link="wr"/><origin xyz="0 -0.25 0"/><axis xyz="0 1 0"/></joint>
  <link name="x"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="free" type="floating"><parent link="base_link"/><child link="x"/></joint>
</robot>

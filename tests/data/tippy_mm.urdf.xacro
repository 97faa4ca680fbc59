<?xml version="1.0"?>
<!--
  The tipping test robot (tippy_mm.urdf) written as xacro: a macro for the two wheels, a property
  for their radius, and an argument tool_offset (default 0.3 m: the end of the rod) for where the
  tool frame sits along the arm. tests/description_errors.rs expands it with the xacro tool.
-->
<robot name="tippy_mm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="tool_offset" default="0.3"/>
  <xacro:property name="wheel_radius" value="0.05"/>
  <link name="base_link">
    <inertial>
      <origin xyz="-0.1 0 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00425" ixy="0" ixz="0" iyy="0.00925" iyz="0" izz="0.013"/>
    </inertial>
    <collision>
      <origin xyz="-0.05 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.3 0.2 0.05"/></geometry>
    </collision>
  </link>

  <xacro:macro name="wheel" params="side y">
    <link name="${side}_wheel">
      <inertial>
        <mass value="0.1"/>
        <inertia ixx="0.0000625" ixy="0" ixz="0" iyy="0.000125" iyz="0" izz="0.0000625"/>
      </inertial>
      <collision>
        <origin xyz="0 0 0" rpy="${pi/2} 0 0"/>
        <geometry><cylinder radius="${wheel_radius}" length="0.02"/></geometry>
      </collision>
    </link>
    <joint name="${side}_wheel_joint" type="continuous">
      <parent link="base_link"/>
      <child link="${side}_wheel"/>
      <origin xyz="0 ${y} 0" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <limit effort="20" velocity="100"/>
    </joint>
  </xacro:macro>
  <xacro:wheel side="right" y="-0.13"/>
  <xacro:wheel side="left" y="0.13"/>

  <link name="caster">
    <collision>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="-0.17 0 -0.03" rpy="0 0 0"/>
  </joint>

  <link name="link">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.0045" iyz="0" izz="0.0045"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="arm_pitch" type="revolute">
    <parent link="base_link"/>
    <child link="link"/>
    <origin xyz="0.1 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="10"/>
  </joint>

  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link"/>
    <child link="tool"/>
    <origin xyz="$(arg tool_offset) 0 0" rpy="0 0 0"/>
  </joint>
</robot>

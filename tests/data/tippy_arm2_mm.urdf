<?xml version="1.0"?>
<!--
  The tipping test robot (tippy_mm.urdf) with a two-link arm: the same 1.9 kg robot, one caster
  0.17 m behind the axle, and two 0.2 m links of 0.25 kg on pitch joints (shoulder 0.10 m ahead of
  the axle and 0.06 m above base_link, elbow at the end of the upper arm; both axes −y, so q = 0
  points a link forward and positive q raises it). Four reduced coordinates for a three-row
  position task: one spare, which the task-space controller's stability_margin uses to drive the
  platform rather than reach (tests/model_violations.rs).
-->
<robot name="tippy_arm2_mm">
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

  <link name="right_wheel">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0000625" ixy="0" ixz="0" iyy="0.000125" iyz="0" izz="0.0000625"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.13 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="100"/>
  </joint>

  <link name="left_wheel">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0000625" ixy="0" ixz="0" iyy="0.000125" iyz="0" izz="0.0000625"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.13 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="100"/>
  </joint>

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

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin xyz="0.1 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="20" velocity="10"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="20" velocity="10"/>
  </joint>

  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>

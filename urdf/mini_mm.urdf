<?xml version="1.0"?>
<!-- Written by scripts/make_platforms.py: a small mobile manipulator, 1.6 kg. -->
<robot name="mini_mm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.9"/>
      <inertia ixx="0.0026175" ixy="0" ixz="0" iyy="0.0052575" iyz="0" izz="0.0075"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.26 0.18 0.05"/></geometry>
    </collision>
  </link>
  <link name="wheel_left_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.03333e-05" ixy="0" ixz="0" iyy="1.8e-05" iyz="0" izz="1.03333e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.11 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.6" velocity="30"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.03333e-05" ixy="0" ixz="0" iyy="1.8e-05" iyz="0" izz="1.03333e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.11 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.6" velocity="30"/>
  </joint>
  <link name="caster_front_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="4e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
  <joint name="caster_front_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_front_link"/>
    <origin xyz="0.11 0 -0.02"/>
  </joint>
  <link name="caster_back_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4e-07" ixy="0" ixz="0" iyy="4e-07" iyz="0" izz="4e-07"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.11 0 -0.02"/>
  </joint>
  <link name="arm_base_link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.05"/>
      <inertia ixx="9.47917e-06" ixy="0" ixz="0" iyy="9.47917e-06" iyz="0" izz="1.5625e-05"/>
    </inertial>
  </link>
  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0.06 0 0.045"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.08"/>
      <inertia ixx="2.13333e-05" ixy="0" ixz="0" iyy="2.13333e-05" iyz="0" izz="2.13333e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.04"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="arm_base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.02"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="1" velocity="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.06"/>
      <mass value="0.07"/>
      <inertia ixx="8.76458e-05" ixy="0" ixz="0" iyy="8.76458e-05" iyz="0" izz="7.29167e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.025 0.025 0.12"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.04"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="1.5" velocity="3"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.05"/>
      <inertia ixx="4.33333e-05" ixy="0" ixz="0" iyy="4.33333e-05" iyz="0" izz="3.33333e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.12"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="2.2" effort="1" velocity="3"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.04"/>
      <inertia ixx="8.33333e-06" ixy="0" ixz="0" iyy="6.66667e-06" iyz="0" izz="4.33333e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.02 0.03 0.04"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" effort="0.5" velocity="3"/>
  </joint>
  <link name="gripper_link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.03"/>
      <inertia ixx="5e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="5e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 0.02"/></geometry>
    </collision>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="link4"/>
    <child link="gripper_link"/>
    <origin xyz="0 0 0.04"/>
  </joint>
  <link name="finger_left_link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.005"/>
      <inertia ixx="1.77083e-07" ixy="0" ixz="0" iyy="1.77083e-07" iyz="0" izz="2.08333e-08"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.005 0.005 0.02"/></geometry>
    </collision>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_link"/>
    <child link="finger_left_link"/>
    <origin xyz="0 0.005 0.02"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.015" effort="5" velocity="0.05"/>
  </joint>
  <link name="finger_right_link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.005"/>
      <inertia ixx="1.77083e-07" ixy="0" ixz="0" iyy="1.77083e-07" iyz="0" izz="2.08333e-08"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.005 0.005 0.02"/></geometry>
    </collision>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_link"/>
    <child link="finger_right_link"/>
    <origin xyz="0 -0.005 0.02"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.015" effort="5" velocity="0.05"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="tool_link">
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="gripper_link"/>
    <child link="tool_link"/>
    <origin xyz="0 0 0.04"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- Written by scripts/make_platforms.py: a large mobile manipulator, about 100 kg. -->
<robot name="big_mm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.13"/>
      <mass value="75"/>
      <inertia ixx="1.9325" ixy="0" ixz="0" iyy="2.9725" iyz="0" izz="3.46"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://big_mm_description/meshes/base.stl"/></geometry>
    </collision>
  </link>
  <link name="wheel_left_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00541667" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.00541667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://big_mm_description/meshes/wheel.stl"/></geometry>
    </collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.26 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="40" velocity="15"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00541667" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.00541667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://big_mm_description/meshes/wheel.stl"/></geometry>
    </collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.26 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="40" velocity="15"/>
  </joint>
  <link name="torso_lift_link">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="10"/>
      <inertia ixx="0.375" ixy="0" ixz="0" iyy="0.333333" iyz="0" izz="0.108333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.2 0.3 0.6"/></geometry>
    </collision>
  </link>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.1 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.35" effort="500" velocity="0.1"/>
    <dynamics damping="100"/>
  </joint>
  <link name="head_pan_link">
    <inertial>
      <origin xyz="0 0 0.025"/>
      <mass value="1"/>
      <inertia ixx="0.00104167" ixy="0" ixz="0" iyy="0.00104167" iyz="0" izz="0.00166667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
    </collision>
  </link>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="head_pan_link"/>
    <origin xyz="0 0 0.42"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="5" velocity="2"/>
  </joint>
  <link name="head_tilt_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00309333" ixy="0" ixz="0" iyy="0.000853333" iyz="0" izz="0.00309333"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.2 0.08"/></geometry>
    </collision>
  </link>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0.03 0 0.07"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="1.4" effort="5" velocity="2"/>
  </joint>
  <link name="shoulder_pan_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.00508333" ixy="0" ixz="0" iyy="0.00508333" iyz="0" izz="0.006"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.1"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="shoulder_pan_link"/>
    <origin xyz="0.15 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="60" velocity="2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="shoulder_lift_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.00366667" ixy="0" ixz="0" iyy="0.00366667" iyz="0" izz="0.00366667"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_pan_link"/>
    <child link="shoulder_lift_link"/>
    <origin xyz="0.1 0 0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.5" effort="120" velocity="2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="upperarm_roll_link">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00213333" ixy="0" ixz="0" iyy="0.0160667" iyz="0" izz="0.0160667"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.08 0.08"/></geometry>
    </collision>
  </link>
  <joint name="upperarm_roll_joint" type="revolute">
    <parent link="shoulder_lift_link"/>
    <child link="upperarm_roll_link"/>
    <origin xyz="0.08 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="40" velocity="2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="elbow_flex_link">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00170667" ixy="0" ixz="0" iyy="0.00218667" iyz="0" izz="0.00218667"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.08"/></geometry>
    </collision>
  </link>
  <joint name="elbow_flex_joint" type="revolute">
    <parent link="upperarm_roll_link"/>
    <child link="elbow_flex_link"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="2.2" effort="60" velocity="2"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="forearm_roll_link">
    <inertial>
      <origin xyz="0.12 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00114333" ixy="0" ixz="0" iyy="0.00786333" iyz="0" izz="0.00786333"/>
    </inertial>
    <collision>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.07 0.07"/></geometry>
    </collision>
  </link>
  <joint name="forearm_roll_joint" type="revolute">
    <parent link="elbow_flex_link"/>
    <child link="forearm_roll_link"/>
    <origin xyz="0.08 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="30" velocity="2"/>
    <dynamics damping="0.5" friction="0.05"/>
  </joint>
  <link name="wrist_flex_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00048" ixy="0" ixz="0" iyy="0.000666667" iyz="0" izz="0.000666667"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.06 0.06"/></geometry>
    </collision>
  </link>
  <joint name="wrist_flex_joint" type="revolute">
    <parent link="forearm_roll_link"/>
    <child link="wrist_flex_link"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.1" upper="2.1" effort="20" velocity="2"/>
    <dynamics damping="0.5" friction="0.05"/>
  </joint>
  <link name="wrist_roll_link">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.000254167" iyz="0" izz="0.000254167"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.06 0.06"/></geometry>
    </collision>
  </link>
  <joint name="wrist_roll_joint" type="revolute">
    <parent link="wrist_flex_link"/>
    <child link="wrist_roll_link"/>
    <origin xyz="0.07 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
    <dynamics damping="0.5" friction="0.05"/>
  </joint>
  <link name="gripper_link">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.000845" ixy="0" ixz="0" iyy="0.000305" iyz="0" izz="0.0009"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.12 0.05"/></geometry>
    </collision>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="wrist_roll_link"/>
    <child link="gripper_link"/>
    <origin xyz="0.05 0 0"/>
  </joint>
  <link name="finger_left_link">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_link"/>
    <child link="finger_left_link"/>
    <origin xyz="0.06 0.01 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="60" velocity="0.05"/>
  </joint>
  <link name="finger_right_link">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_link"/>
    <child link="finger_right_link"/>
    <origin xyz="0.06 -0.01 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="60" velocity="0.05"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="gripper_tool_frame">
  </link>
  <joint name="gripper_tool_joint" type="fixed">
    <parent link="gripper_link"/>
    <child link="gripper_tool_frame"/>
    <origin xyz="0.12 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- A realistic small mobile manipulator in the style of a TurtleBot3 with a 4-DoF arm:
     a massless base_footprint root fixed to the real base, wheel joints with rpy ±1.57 (so the
     axes are horizontal only to about 1e-3; the right one points to −y), a box-shaped sliding
     caster, sensor links, mesh collisions on the arm and a prismatic gripper with a mimic joint. -->
<robot name="realistic_mm">
  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.010" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="-0.032 0 0.070" rpy="0 0 0"/>
      <mass value="1.3729"/>
      <inertia ixx="8.7e-03" ixy="-4.7e-05" ixz="1.1e-04" iyy="8.6e-03" iyz="-3.5e-06" izz="1.4e-02"/>
    </inertial>
    <collision>
      <origin xyz="-0.064 0 0.047" rpy="0 0 0"/>
      <geometry><box size="0.265 0.265 0.089"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0.0 0.144 0.023" rpy="-1.57 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_left_link">
    <inertial>
      <mass value="0.0284989"/>
      <inertia ixx="1.11756e-05" ixy="0" ixz="0" iyy="1.11924e-05" iyz="0" izz="2.07126e-05"/>
    </inertial>
    <collision>
      <geometry><cylinder length="0.018" radius="0.033"/></geometry>
    </collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0.0 -0.144 0.023" rpy="1.57 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <mass value="0.0284989"/>
      <inertia ixx="1.11756e-05" ixy="0" ixz="0" iyy="1.11924e-05" iyz="0" izz="2.07126e-05"/>
    </inertial>
    <collision>
      <geometry><cylinder length="0.018" radius="0.033"/></geometry>
    </collision>
  </link>

  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.081 0 -0.004" rpy="-1.57 0 0"/>
  </joint>
  <link name="caster_back_link">
    <inertial>
      <mass value="0.005"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.030 0.009 0.020"/></geometry>
    </collision>
  </link>

  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
    <origin xyz="-0.032 0 0.068" rpy="0 0 0"/>
  </joint>
  <link name="imu_link"/>

  <joint name="scan_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_scan"/>
    <origin xyz="-0.064 0 0.122" rpy="0 0 0"/>
  </joint>
  <link name="base_scan">
    <inertial>
      <mass value="0.114"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0.015 0 -0.0065" rpy="0 0 0"/>
      <geometry><cylinder length="0.0315" radius="0.055"/></geometry>
    </collision>
  </link>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="-0.092 0 0.091" rpy="0 0 0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.0003 0 -0.0007" rpy="0 0 0"/>
      <mass value="0.079"/>
      <inertia ixx="1.2e-05" ixy="0" ixz="0" iyy="1.2e-05" iyz="0" izz="1.9e-05"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/link1.stl" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.012 0 0.017" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="4.8" effort="1" lower="-2.83" upper="2.83"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="-0.0003 0.0005 0.047" rpy="0 0 0"/>
      <mass value="0.098"/>
      <inertia ixx="3.5e-05" ixy="0" ixz="0" iyy="3.3e-05" iyz="0" izz="1.9e-05"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/link2.stl"/></geometry></collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.0595" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="4.8" effort="1" lower="-1.79" upper="1.57"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.0103 0.0004 0.101" rpy="0 0 0"/>
      <mass value="0.139"/>
      <inertia ixx="3.3e-04" ixy="0" ixz="-3.5e-05" iyy="3.4e-04" iyz="0" izz="6.0e-05"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/link3.stl"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.024 0 0.128" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="4.8" effort="1" lower="-0.94" upper="1.38"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.090 0.0004 0" rpy="0 0 0"/>
      <mass value="0.133"/>
      <inertia ixx="3.0e-05" ixy="0" ixz="0" iyy="2.4e-04" iyz="0" izz="2.5e-04"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/link4.stl"/></geometry></collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.124 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="4.8" effort="1" lower="-1.79" upper="2.04"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.044 0 0.009" rpy="0 0 0"/>
      <mass value="0.143"/>
      <inertia ixx="8.0e-05" ixy="0" ixz="0" iyy="7.6e-05" iyz="0" izz="9.3e-05"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/link5.stl"/></geometry></collision>
  </link>
  <joint name="gripper" type="prismatic">
    <parent link="link5"/>
    <child link="gripper_link"/>
    <origin xyz="0.0817 0.021 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit velocity="4.8" effort="1" lower="-0.010" upper="0.019"/>
  </joint>
  <link name="gripper_link">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/gripper_left_palm.stl"/></geometry></collision>
  </link>
  <joint name="gripper_sub" type="prismatic">
    <parent link="link5"/>
    <child link="gripper_link_sub"/>
    <origin xyz="0.0817 -0.021 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit velocity="4.8" effort="1" lower="-0.010" upper="0.019"/>
    <mimic joint="gripper" multiplier="1"/>
  </joint>
  <link name="gripper_link_sub">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <collision><geometry><mesh filename="package://arm/meshes/gripper_right_palm.stl"/></geometry></collision>
  </link>
  <joint name="end_effector_joint" type="fixed">
    <parent link="link5"/>
    <child link="end_effector_link"/>
    <origin xyz="0.126 0 0" rpy="0 0 0"/>
  </joint>
  <link name="end_effector_link"/>
</robot>

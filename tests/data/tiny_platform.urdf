<?xml version="1.0"?>
<!-- A 1 kg two-wheel platform without an arm: 33 mm wheels 0.16 m apart, two spherical casters
     behind the axle, the centre of mass between the axle and the casters. The light, small
     robot on which the Rapier plant's contact solve had not converged in turns (mobman's
     tests/platforms.rs drives it). -->
<robot name="tiny_platform">
  <link name="base_link">
    <inertial>
      <origin xyz="-0.030 0 0.025" rpy="0 0 0"/>
      <mass value="0.90"/>
      <inertia ixx="1.6e-03" ixy="0" ixz="0" iyy="2.4e-03" iyz="0" izz="3.6e-03"/>
    </inertial>
    <collision>
      <origin xyz="-0.030 0 0.030" rpy="0 0 0"/>
      <geometry><box size="0.16 0.12 0.03"/></geometry>
    </collision>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0 0.08 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_left_link">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="9.0e-06" ixy="0" ixz="0" iyy="9.0e-06" iyz="0" izz="1.6e-05"/>
    </inertial>
    <collision>
      <geometry><cylinder length="0.012" radius="0.033"/></geometry>
    </collision>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_right_link">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="9.0e-06" ixy="0" ixz="0" iyy="9.0e-06" iyz="0" izz="1.6e-05"/>
    </inertial>
    <collision>
      <geometry><cylinder length="0.012" radius="0.033"/></geometry>
    </collision>
  </link>

  <joint name="caster_left_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_left_link"/>
    <origin xyz="-0.09 0.04 -0.023" rpy="0 0 0"/>
  </joint>
  <link name="caster_left_link">
    <inertial>
      <mass value="0.002"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>

  <joint name="caster_right_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_right_link"/>
    <origin xyz="-0.09 -0.04 -0.023" rpy="0 0 0"/>
  </joint>
  <link name="caster_right_link">
    <inertial>
      <mass value="0.002"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.010"/></geometry>
    </collision>
  </link>
</robot>

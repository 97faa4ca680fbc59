<?xml version="1.0"?>
<!--
  The one-link mobile manipulator of Chapter 3 of "Modeling and Control of Mobile Manipulators"
  (UCD-ARR-97-02-15-01, 1997), with the report's masses and inertias (docs/ERRATA.md table).

  Printed values: m_p 100, m_w 8, I_p 8, I_w 0.1; m_m 10, I_m 0.2. The report gives no geometry.

  Chosen once where the report is silent (also in README.md):
  - Geometry as in Chapter 4 where it has a counterpart: r_w = r_c = 0.075, d1 = 0.2, e = 0.0375.
    d2 = 0.1 (platform centre of mass ahead of P_w), d3 = 0.1 (joint ahead of P_w),
    L0 = 0.1375 (joint at r_c + e + L0 = 0.25 m above the ground), L3 = 0.3 (link length, the end
    effector is its tip), L_c3 = 0.1 (link centre of mass from the joint).
  - Frames: root link base_link at P_w, the axle mid-point, at wheel-centre height; x forward,
    y left, z up (ROS REP 103).
  - I_p = 8 is the platform's yaw inertia about its own centre of mass (report::chapter3 adds
    m_p d2² to turn it into the ERRATA's I_p about P_w).
  - I_w = 0.1 about the axle; I_d = I_w / 2 = 0.05 about a diameter (thin disc).
  - The link is a slender rod whose transverse inertias about the joint are I_m = 0.2 (so
    0.2 − 10·0.1² = 0.1 about its centre of mass); its axial inertia, 1e-4, is not 0 only so that
    the inertia is positive definite, and report::chapter3 carries it (I_a) in the closed form.
  - The joint axis is −y: q3 = 0 points the link forward horizontally, positive q3 raises it
    (elevation, as ERRATA reads (3.16)).
  - Casters: one frictionless front support, a massless sphere of radius 0.03 m, 0.4 m ahead of
    P_w (three-point support). It carries load and adds no traction.
  - Effort limits: the report gives none. mobman takes URDF effort limits as the default torque
    limits of a run, so they are set to 1000 N m, far above what any report simulation asks
    (at most 206 N m, Chapter 3), so that they never bind.
-->
<robot name="report_ch3">
  <link name="base_link">
    <inertial>
      <origin xyz="0.1 0 0.05" rpy="0 0 0"/>
      <mass value="100"/>
      <inertia ixx="5" ixy="0" ixz="0" iyy="5" iyz="0" izz="8"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.6 0.3 0.06"/></geometry>
    </collision>
  </link>

  <link name="right_wheel">
    <inertial>
      <mass value="8"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.2 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1000" velocity="100"/>
  </joint>

  <link name="left_wheel">
    <inertial>
      <mass value="8"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.075" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1000" velocity="100"/>
  </joint>

  <link name="caster">
    <collision>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster"/>
    <origin xyz="0.4 0 -0.045" rpy="0 0 0"/>
  </joint>

  <link name="link">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="arm_pitch" type="revolute">
    <parent link="base_link"/>
    <child link="link"/>
    <origin xyz="0.1 0 0.175" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1000" velocity="10"/>
  </joint>

  <link name="tool"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>

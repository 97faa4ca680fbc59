<?xml version="1.0"?>
<!--
  urdf/report_ch4.urdf with an 8 kg payload (a 0.1 m sphere of inertia 0.004 kg m²) at the tool.
  The three-link mobile manipulator of Chapter 4 of "Modeling and Control of Mobile Manipulators"
  (UCD-ARR-97-02-15-01, 1997), with the report's masses, inertias and lengths (docs/ERRATA.md table).

  Printed values: m_p 90, m_w 5, I_p 9, I_w 0.5; links m 2/5/5, I 0.15/0.25/0.25, L 0.4/0.4/0.4,
  L_c 0.2/0.2/0.2; r_w 0.075, d1 0.2, d2 0.35, e 0.0375.

  Chosen once where the report is silent (also in README.md):
  - Frames: root link base_link at P_w, the axle mid-point, at wheel-centre height (0.075 m above
    the ground); x forward, y left, z up (ROS REP 103).
  - I_p = 9 is the platform's yaw inertia about its own centre of mass, which is d2 = 0.35 m ahead
    of P_w (0.05 m above the axle; the height does not enter the planar dynamics). Its roll and
    pitch inertias (5, 5) do not enter the no-slip dynamics either.
  - I_w = 0.5 is each wheel's inertia about its axle; I_d = I_w / 2 = 0.25 about a diameter (a
    thin disc, the triangle-inequality limit).
  - The arm base (joint arm_yaw, q3) is d3 = 0.40 m ahead of P_w and e = 0.0375 m above the axle:
    the shoulder (joint arm_shoulder, q4) is at r_w + e + L1 = 0.5125 m, as ERRATA infers.
  - I1 = 0.15 is link 1's inertia about its own (vertical) axis, the only one that enters.
    I2 = I3 = 0.25 are links 2 and 3's transverse inertias about their joints (so 0.25 − 5·0.2² =
    0.05 about their centres of mass). Slender links: their axial inertia, 1e-4 kg m², is not 0
    only so that the inertia is positive definite; report::chapter4 carries it as two extra
    parameters, zero in the report.
  - Pitch axes are −y, so that q4 = q5 = 0 is the arm stretched horizontally forward and a positive
    angle raises it (the report's potential (4.2)).
  - Casters: one frictionless front support, a massless sphere of radius 0.03 m fixed to the
    platform 0.7 m ahead of P_w (three-point support: the wheel loads are defined). Its mass, if
    any, is in m_p. It carries load and adds no traction, so it does not change the no-slip
    dynamics.
  - The end effector is the tip of link 3 (link "tool").
  - Effort limits: the report gives none. mobman takes URDF effort limits as the default torque
    limits of a run, so they are set to 1000 N m, far above what any report simulation asks
    (at most 206 N m, Chapter 3), so that they never bind.
-->
<robot name="report_ch4_payload">
  <link name="base_link">
    <inertial>
      <origin xyz="0.35 0 0.05" rpy="0 0 0"/>
      <mass value="90"/>
      <inertia ixx="5" ixy="0" ixz="0" iyy="5" iyz="0" izz="9"/>
    </inertial>
    <collision>
      <origin xyz="0.35 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.9 0.3 0.06"/></geometry>
    </collision>
  </link>

  <link name="right_wheel">
    <inertial>
      <mass value="5"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.25"/>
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
      <mass value="5"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.25"/>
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
    <origin xyz="0.7 0 -0.045" rpy="0 0 0"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.15"/>
    </inertial>
  </link>
  <joint name="arm_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.4 0 0.0375" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="arm_shoulder" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="1000" velocity="10"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="arm_elbow" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.6" upper="2.6" effort="1000" velocity="10"/>
  </joint>

  <link name="tool">
    <inertial>
      <mass value="8"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
</robot>

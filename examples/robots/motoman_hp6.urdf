<?xml version="1.0"?>
<!--
  Motoman HP6 (the paper's robot), written for cellctl from the public kinematic facts collected in
  docs/hp6.md. No official URDF exists.

  Derivation: the standard DH chain of the HP6 (d, a, alpha per link:
  1: 0, 0.150, -pi/2   2: 0, 0.570, -pi   3: 0, 0.155, -pi/2   4: -d4, 0, +pi/2
  5: 0, 0, -pi/2       6: -0.095, 0, +pi), with
  - the base frame on the mounting face, 0.450 m below the shoulder (L) axis (likely);
  - d4 = 0.640 m (uncertain: another model gives 0.635; 0.640 matches the advertised 1378 mm reach);
  - joint zero = the mastering pose q_DH = [0, -90deg, 0, 0, -90deg, 0] (upper arm vertical, forearm
    horizontal, flange pointing down), folded into each joint's origin rotation, so that
    q_urdf = q_DH - q_mastering;
  - joint directions are the DH chain's (z of each DH frame), not the pendant's sign convention.
  Joint origin i = Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1}) Rz(mastering_i), written as xyz / rpy.

  Limits (degrees, relative to mastering): S +-170, L -90..155, U clamped to +-170 (the published
  -175..250 span is not a plain joint limit), R +-180, B +-135 about flange-down, T +-360 (likely).
  Velocities: the MH6 successor's 220, 200, 220, 410, 410, 610 deg/s, as labelled defaults (the HP6's
  were not found). Masses and inertias are placeholders: this model is for kinematics only.
  tool0: the flange, Z out of the flange face.
  base: the controller's robot frame (jobs and reported positions are in it), on the S axis at the
  L-axis height, 0.450 m above the mounting face, as ROS-Industrial's Motoman packages model it.
-->
<robot name="motoman_hp6">
  <link name="base_link"/>
  <link name="link_s"/>
  <link name="link_l"/>
  <link name="link_u"/>
  <link name="link_r"/>
  <link name="link_b"/>
  <link name="link_t"/>
  <link name="tool0"/>
  <link name="base"/>

  <joint name="joint_s" type="revolute">
    <parent link="base_link"/>
    <child link="link_s"/>
    <origin xyz="0 0 0.450" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" effort="100" velocity="3.8397243544"/>
  </joint>
  <joint name="joint_l" type="revolute">
    <parent link="link_s"/>
    <child link="link_l"/>
    <origin xyz="0.150 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963268" upper="2.7052603406" effort="100" velocity="3.4906585040"/>
  </joint>
  <joint name="joint_u" type="revolute">
    <parent link="link_l"/>
    <child link="link_u"/>
    <origin xyz="0.570 0 0" rpy="-3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" effort="100" velocity="3.8397243544"/>
  </joint>
  <joint name="joint_r" type="revolute">
    <parent link="link_u"/>
    <child link="link_r"/>
    <origin xyz="0.155 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415926536" upper="3.1415926536" effort="100" velocity="7.1558499331"/>
  </joint>
  <joint name="joint_b" type="revolute">
    <parent link="link_r"/>
    <child link="link_b"/>
    <origin xyz="0 0 -0.640" rpy="0 1.5707963267948966 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3561944902" upper="2.3561944902" effort="100" velocity="7.1558499331"/>
  </joint>
  <joint name="joint_t" type="revolute">
    <parent link="link_b"/>
    <child link="link_t"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853072" upper="6.2831853072" effort="100" velocity="10.6465084371"/>
  </joint>
  <joint name="joint_t-tool0" type="fixed">
    <parent link="link_t"/>
    <child link="tool0"/>
    <origin xyz="0 0 -0.095" rpy="3.141592653589793 0 0"/>
  </joint>
  <joint name="base_link-base" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0.450" rpy="0 0 0"/>
  </joint>
</robot>

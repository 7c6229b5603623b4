<?xml version="1.0"?>
<!--
  arm6: a generic 6-DoF industrial arm with a spherical wrist (shoulder pan, shoulder lift, elbow,
  wrist 1 roll, wrist 2 pitch, wrist 3 roll), about the size of a UR5 or a KUKA KR 6 (0.93 m reach
  from the shoulder). Written for apple's tests, to run the same kinematics and controller on a
  second arm; it is NOT a vendor model, and every value in it is ASSUMED:
    - link offsets: base to shoulder pan 0.20 m, pan to shoulder lift 0.20 m, upper arm 0.45 m,
      elbow to wrist 1 0.10 m, wrist 1 to the wrist centre 0.30 m, wrist centre to flange 0.08 m
      (1.33 m from the base to the flange at the zero configuration, arm pointing straight up);
    - joint position limits (deg): +-170, +-120, +-150, +-175, +-120, +-350;
    - joint velocity limits (deg/s): 150 150 180 225 225 300;
    - joint torque limits (N m): 150 150 100 28 28 12;
    - link masses and inertias: solid cylinders of the collision radius and length.
  Frame convention (as in models/apple/apple_iiwa14.urdf): at the zero configuration every link
  frame is parallel to base_link, whose z axis points up; the joints turn about z, y, y, z, y, z.
  The three wrist axes meet at the wrist centre (the origin of wrist_2_link and wrist_3_link).
  tool0 is the flange frame: z out of the flange, x turned -90 deg about z from wrist_3_link (an
  assumed pin convention, which also gives the loader and KDL a rotated origin to agree on).
  Collision geometry: each <cylinder> is read by apple as a capsule of the same radius whose
  segment is the cylinder's axis (apple::robot::Model::capsules()).
-->
<robot name="arm6">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/>
      <inertia ixx="0.02143" ixy="0" ixz="0" iyy="0.02143" iyz="0" izz="0.0162"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.09" length="0.2"/></geometry></collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.6179938779914944" effort="150"/>
  </joint>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0 0.1"/><mass value="3.7"/>
      <inertia ixx="0.018253" ixy="0" ixz="0" iyy="0.018253" iyz="0" izz="0.01184"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.08" length="0.2"/></geometry></collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.6179938779914944" effort="150"/>
  </joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="0 0 0.225"/><mass value="8.4"/>
      <inertia ixx="0.15204" ixy="0" ixz="0" iyy="0.15204" iyz="0" izz="0.02058"/></inertial>
    <collision><origin xyz="0 0 0.225"/><geometry><cylinder radius="0.07" length="0.45"/></geometry></collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="3.141592653589793" effort="100"/>
  </joint>
  <link name="forearm_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="1.5"/>
      <inertia ixx="0.0026" ixy="0" ixz="0" iyy="0.0026" iyz="0" izz="0.0027"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" velocity="3.9269908169872414" effort="28"/>
  </joint>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.0"/>
      <inertia ixx="0.016513" ixy="0" ixz="0" iyy="0.016513" iyz="0" izz="0.003025"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.055" length="0.3"/></geometry></collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="3.9269908169872414" effort="28"/>
  </joint>
  <link name="wrist_2_link">
    <!-- the wrist housing, a cylinder along the wrist 2 axis (y) -->
    <inertial><origin xyz="0 0 0"/><mass value="1.2"/>
      <inertia ixx="0.00219" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.00219"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry></collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" velocity="5.235987755982989" effort="12"/>
  </joint>
  <link name="wrist_3_link">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.3"/>
      <inertia ixx="0.00028" ixy="0" ixz="0" iyy="0.00028" iyz="0" izz="0.00024"/></inertial>
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.04" length="0.08"/></geometry></collision>
  </link>

  <joint name="tool0_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0 0.08" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <link name="tool0"/>
</robot>

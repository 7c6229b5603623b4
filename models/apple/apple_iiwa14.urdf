<?xml version="1.0"?>
<!--
  APPLE platform arm: KUKA LBR iiwa 14 R820 on the Linde CitiTruck mount, with the Velvet Fingers 2
  palm, its finger-tip centre (TCP) and the palm depth camera as frames. Written for apple from
  shared/FACTS.md:
    - link offsets along the chain: base to joint 2 0.36 m, joint 2 to joint 4 0.42 m, joint 4 to
      joint 6 0.40 m, joint 6 to flange 0.126 m (1.306 m in all at the zero configuration);
    - joint position limits (rad) and velocity limits (iiwa 14, 85 85 100 75 130 135 135 deg/s);
    - mount (0.114, -0.265, 0.595) m, rpy (0, pi/2, -pi/4) on the truck base;
    - gripper on link 7 at 0.065 m, rpy (0, -pi/2, 0).
  Frame convention (ours): at the zero configuration every link frame is parallel to iiwa_link_0,
  whose z axis runs along the arm; the joints turn about z, y, z, -y, z, y, z. The split of the two
  long segments at joints 1/3/5 (0.1575 + 0.2025, 0.2045 + 0.2155, 0.1845 + 0.2155, 0.081 + 0.045)
  follows the iiwa's published drawing.
  ASSUMED (not published): link masses and inertias (solid cylinders of the collision radius),
  joint torque limits (the iiwa 14 data sheet class: 320 320 176 176 110 40 40 N m), the palm
  camera and TCP placement, and the collision capsules.
  Collision geometry: each <cylinder> is read by apple as a capsule of the same radius whose
  segment is the cylinder's axis (apple::robot::Model::capsules()).
-->
<robot name="apple_iiwa14">
  <link name="truck_base"/>

  <joint name="arm_mount" type="fixed">
    <parent link="truck_base"/>
    <child link="iiwa_link_0"/>
    <origin xyz="0.114 -0.265 0.595" rpy="0 1.5707963267948966 -0.7853981633974483"/>
  </joint>

  <link name="iiwa_link_0">
    <inertial><origin xyz="0 0 0.07"/><mass value="5.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial>
    <collision><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.09" length="0.14"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/><child link="iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="1.4835298641951802" effort="320"/>
  </joint>
  <link name="iiwa_link_1">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/>
      <inertia ixx="0.0197" ixy="0" ixz="0" iyy="0.0197" iyz="0" izz="0.0128"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.08" length="0.2"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/><child link="iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="1.4835298641951802" effort="320"/>
  </joint>
  <link name="iiwa_link_2">
    <inertial><origin xyz="0 0 0.1"/><mass value="4.0"/>
      <inertia ixx="0.0197" ixy="0" ixz="0" iyy="0.0197" iyz="0" izz="0.0128"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.08" length="0.2"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/><child link="iiwa_link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="1.7453292519943295" effort="176"/>
  </joint>
  <link name="iiwa_link_3">
    <inertial><origin xyz="0 0 0.11"/><mass value="3.0"/>
      <inertia ixx="0.0163" ixy="0" ixz="0" iyy="0.0163" iyz="0" izz="0.0084"/></inertial>
    <collision><origin xyz="0 0 0.11"/><geometry><cylinder radius="0.075" length="0.22"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/><child link="iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="1.3089969389957472" effort="176"/>
  </joint>
  <link name="iiwa_link_4">
    <inertial><origin xyz="0 0 0.09"/><mass value="2.7"/>
      <inertia ixx="0.0114" ixy="0" ixz="0" iyy="0.0114" iyz="0" izz="0.0076"/></inertial>
    <collision><origin xyz="0 0 0.09"/><geometry><cylinder radius="0.075" length="0.18"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/><child link="iiwa_link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="2.2689280275926285" effort="110"/>
  </joint>
  <link name="iiwa_link_5">
    <inertial><origin xyz="0 0 0.11"/><mass value="1.7"/>
      <inertia ixx="0.0089" ixy="0" ixz="0" iyy="0.0089" iyz="0" izz="0.0042"/></inertial>
    <collision><origin xyz="0 0 0.11"/><geometry><cylinder radius="0.07" length="0.22"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/><child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="2.356194490192345" effort="40"/>
  </joint>
  <link name="iiwa_link_6">
    <inertial><origin xyz="0 0 0.04"/><mass value="1.8"/>
      <inertia ixx="0.0032" ixy="0" ixz="0" iyy="0.0032" iyz="0" izz="0.0044"/></inertial>
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.07" length="0.08"/></geometry></collision>
  </link>

  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/><child link="iiwa_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.054" upper="3.054" velocity="2.356194490192345" effort="40"/>
  </joint>
  <link name="iiwa_link_7">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0004"/></inertial>
    <collision><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.05" length="0.06"/></geometry></collision>
  </link>

  <joint name="iiwa_flange_joint" type="fixed">
    <parent link="iiwa_link_7"/><child link="iiwa_flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="iiwa_flange"/>

  <!-- Velvet Fingers 2. Palm frame: x is the approach axis, z the gripper's vertical axis. -->
  <joint name="gripper_mount" type="fixed">
    <parent link="iiwa_link_7"/><child link="palm"/>
    <origin xyz="0 0 0.065" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="palm">
    <inertial><origin xyz="0.06 0 0"/><mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
    <!-- gripper body: its capsule ends at palm x = 0.13 m, just past the finger pivots at 0.121 m,
         so a grasped object in front of the pivots does not count as a collision of the palm. The
         fingers move, so they are not here (the mission models them as spheres). -->
    <collision><origin xyz="0.035 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.07"/></geometry></collision>
  </link>

  <!-- ASSUMED: finger-tip centre of the half-closed hand, on the approach axis. -->
  <joint name="tcp_joint" type="fixed">
    <parent link="palm"/><child link="tcp"/>
    <origin xyz="0.22 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>

  <!-- ASSUMED: palm depth camera, optical frame (z forward along the approach axis, x right, y down). -->
  <joint name="palm_camera_joint" type="fixed">
    <parent link="palm"/><child link="palm_camera"/>
    <origin xyz="0.09 0 0.05" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="palm_camera"/>
</robot>

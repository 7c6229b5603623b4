<?xml version="1.0"?>
<!--
  iiwa14_on_base: a mobile manipulator for apple's tests, so the same kinematics and controller run
  a 10-DoF robot: a holonomic planar base (prismatic x, prismatic y, revolute yaw, all actuated,
  moving in the world frame) carrying the KUKA LBR iiwa 14 R820 upright, with the Velvet Fingers 2
  palm and its TCP. Written for apple; it is NOT a vendor model.
  The arm (iiwa_link_0 to tcp) is copied from models/apple/apple_iiwa14.urdf and shares its numbers,
  frame convention and assumptions (see that file's header); only its mount differs.
  ASSUMED: the base joints' workspace (+-5 m in x and y, +-360 deg in yaw; the base has no physical
  stop, these bound the planning workspace), their velocity limits (1.0 m/s, 1.5 rad/s) and force or
  torque limits (500 N, 200 N m), the base body (0.8 x 0.6 x 0.5 m, 80 kg, as a solid box), and the
  arm mount on the base (0.15 0 0.55) m, upright. The two virtual links between the prismatic
  joints carry no mass.
  Collision geometry: each <cylinder> is read by apple as a capsule of the same radius whose
  segment is the cylinder's axis (apple::robot::Model::capsules()).
-->
<robot name="iiwa14_on_base">
  <link name="world"/>

  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/><child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-5.0" upper="5.0" velocity="1.0" effort="500"/>
  </joint>
  <link name="base_x_link"/>

  <joint name="base_y_joint" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-5.0" upper="5.0" velocity="1.0" effort="500"/>
  </joint>
  <link name="base_y_link"/>

  <joint name="base_yaw_joint" type="revolute">
    <parent link="base_y_link"/><child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="1.5" effort="200"/>
  </joint>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.25"/><mass value="80.0"/>
      <inertia ixx="4.0667" ixy="0" ixz="0" iyy="5.9333" iyz="0" izz="6.6667"/></inertial>
    <!-- the base body as one capsule along its length (x) -->
    <collision><origin xyz="0 0 0.25" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.3" length="0.2"/></geometry></collision>
  </link>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="iiwa_link_0"/>
    <origin xyz="0.15 0 0.55" rpy="0 0 0"/>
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
</robot>

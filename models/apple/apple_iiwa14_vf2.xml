<!--
  APPLE arm for MuJoCo: KUKA LBR iiwa 14 R820 with the Velvet Fingers 2, the body tree only. The
  scenario generator (src/sim/mjcf.cpp) includes this file inside the truck body "truck_base", and
  models/apple/apple_iiwa14_vf2_actuation.xml at the top level. Requires the scene's
  <compiler angle="radian" eulerseq="XYZ"/> (euler = URDF rpy: extrinsic x, y, z).

  Matches models/apple/apple_iiwa14.urdf exactly: every body below has the URDF link's name and the
  URDF joint <origin> as pos/euler, so body frames equal the URDF link frames (src/sim/test checks
  them against apple::robot::forward_kinematics to 1e-9). Fixed URDF frames without mass are sites
  (iiwa_flange, tcp, palm_camera); the MuJoCo camera "palm_camera" is the optical frame turned by pi
  about x (MuJoCo cameras look along -z with y up).

  Velvet Fingers 2 (sizes from shared/FACTS.md; ASSUMED where marked):
  - finger pivots 0.121 m in front of the palm origin on the palm x axis, 0.032 m apart (y = +-0.016),
    turning about the palm z axis; at 0 rad the fingers point sideways (open), at pi/2 forward;
  - proximal and distal phalanx 0.075 m each (ASSUMED split of the 0.150 m finger), 0.064 m wide;
  - pads: a box on the inner face of each phalanx, frictionless (condim 1, priority 1); the belt force
    comes from the belt model of src/sim/gripper_model.cpp;
  - distal joints are passive, pushed open (towards straight) by a preloaded spring against their
    lower limit (ASSUMED stiffness 0.2 N m/rad, springref -2 rad: 0.4 N m preload).
  Collision classes: robot geoms contype 2 / conaffinity 1 (collide with goods, pallets and the hall,
  never with each other or with the truck).
-->
<mujoco>
  <body name="iiwa_link_0" childclass="apple_robot" pos="0.114 -0.265 0.595" euler="0 1.5707963267948966 -0.7853981633974483">
    <inertial pos="0 0 0.07" mass="5.0" diaginertia="0.03 0.03 0.02"/>
    <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.14" size="0.09"/>
    <body name="iiwa_link_1" pos="0 0 0.1575">
      <joint name="iiwa_joint_1" axis="0 0 1" range="-2.967 2.967"/>
      <inertial pos="0 0 0.1" mass="4.0" diaginertia="0.0197 0.0197 0.0128"/>
      <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.2" size="0.08"/>
      <body name="iiwa_link_2" pos="0 0 0.2025">
        <joint name="iiwa_joint_2" axis="0 1 0" range="-2.094 2.094"/>
        <inertial pos="0 0 0.1" mass="4.0" diaginertia="0.0197 0.0197 0.0128"/>
        <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.2" size="0.08"/>
        <body name="iiwa_link_3" pos="0 0 0.2045">
          <joint name="iiwa_joint_3" axis="0 0 1" range="-2.967 2.967"/>
          <inertial pos="0 0 0.11" mass="3.0" diaginertia="0.0163 0.0163 0.0084"/>
          <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.22" size="0.075"/>
          <body name="iiwa_link_4" pos="0 0 0.2155">
            <joint name="iiwa_joint_4" axis="0 -1 0" range="-2.094 2.094"/>
            <inertial pos="0 0 0.09" mass="2.7" diaginertia="0.0114 0.0114 0.0076"/>
            <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.18" size="0.075"/>
            <body name="iiwa_link_5" pos="0 0 0.1845">
              <joint name="iiwa_joint_5" axis="0 0 1" range="-2.967 2.967"/>
              <inertial pos="0 0 0.11" mass="1.7" diaginertia="0.0089 0.0089 0.0042"/>
              <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.22" size="0.07"/>
              <body name="iiwa_link_6" pos="0 0 0.2155">
                <joint name="iiwa_joint_6" axis="0 1 0" range="-2.094 2.094"/>
                <inertial pos="0 0 0.04" mass="1.8" diaginertia="0.0032 0.0032 0.0044"/>
                <geom class="apple_robot" type="capsule" fromto="0 0 0 0 0 0.08" size="0.07"/>
                <body name="iiwa_link_7" pos="0 0 0.081">
                  <joint name="iiwa_joint_7" axis="0 0 1" range="-3.054 3.054"/>
                  <inertial pos="0 0 0.03" mass="0.3" diaginertia="0.0003 0.0003 0.0004"/>
                  <geom class="apple_robot" type="cylinder" fromto="0 0 0 0 0 0.06" size="0.05"/>
                  <site name="iiwa_flange" pos="0 0 0.045"/>

                  <!-- Velvet Fingers 2: palm x = approach axis, z = the gripper's vertical axis. -->
                  <body name="palm" pos="0 0 0.065" euler="0 -1.5707963267948966 0">
                    <inertial pos="0.06 0 0" mass="1.2" diaginertia="0.002 0.003 0.003"/>
                    <geom class="apple_robot" type="cylinder" fromto="0 0 0 0.12 0 0" size="0.06"/>
                    <site name="tcp" pos="0.22 0 0"/>
                    <site name="palm_camera" pos="0.09 0 0.05" euler="-1.5707963267948966 0 -1.5707963267948966"/>
                    <camera name="palm_camera" pos="0.09 0 0.05" euler="1.5707963267948966 0 -1.5707963267948966" fovy="45"/>

                    <body name="vf2_left_proximal" pos="0.121 0.016 0" euler="0 0 1.5707963267948966">
                      <joint name="vf2_left_proximal" class="vf2_proximal" axis="0 0 -1"/>
                      <inertial pos="0.0375 0 0" mass="0.08" diaginertia="0.00003 0.00004 0.00004"/>
                      <geom class="apple_robot" type="box" pos="0.0375 0 0" size="0.0375 0.008 0.032"/>
                      <geom name="vf2_pad_left_proximal" class="vf2_pad" pos="0.0375 -0.011 0"/>
                      <body name="vf2_left_distal" pos="0.075 0 0">
                        <joint name="vf2_left_distal" class="vf2_distal" axis="0 0 -1"/>
                        <inertial pos="0.0375 0 0" mass="0.06" diaginertia="0.00002 0.00003 0.00003"/>
                        <geom class="apple_robot" type="box" pos="0.0375 0 0" size="0.0375 0.008 0.032"/>
                        <geom name="vf2_pad_left_distal" class="vf2_pad" pos="0.0375 -0.011 0"/>
                      </body>
                    </body>
                    <body name="vf2_right_proximal" pos="0.121 -0.016 0" euler="0 0 -1.5707963267948966">
                      <joint name="vf2_right_proximal" class="vf2_proximal" axis="0 0 1"/>
                      <inertial pos="0.0375 0 0" mass="0.08" diaginertia="0.00003 0.00004 0.00004"/>
                      <geom class="apple_robot" type="box" pos="0.0375 0 0" size="0.0375 0.008 0.032"/>
                      <geom name="vf2_pad_right_proximal" class="vf2_pad" pos="0.0375 0.011 0"/>
                      <body name="vf2_right_distal" pos="0.075 0 0">
                        <joint name="vf2_right_distal" class="vf2_distal" axis="0 0 1"/>
                        <inertial pos="0.0375 0 0" mass="0.06" diaginertia="0.00002 0.00003 0.00003"/>
                        <geom class="apple_robot" type="box" pos="0.0375 0 0" size="0.0375 0.008 0.032"/>
                        <geom name="vf2_pad_right_distal" class="vf2_pad" pos="0.0375 0.011 0"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</mujoco>

<!--
  Defaults, coupling, actuators and sensors of models/apple/apple_iiwa14_vf2.xml (included at the
  top level of the scene by src/sim/mjcf.cpp).
  - Arm: one torque motor per joint, ctrlrange = the URDF effort limits (ASSUMED data-sheet class
    320 320 176 176 110 40 40 N m); the joint-level controller of src/sim/arm_controller.cpp writes
    ctrl. Joint damping 0.5 N m s/rad and armature 0.1 kg m^2 (ASSUMED, the drives' reflected inertia).
  - Gripper: one closing motor on the tendon "vf2_closing" = 0.5 (q_lp + q_rp) + 0.25 (q_ld + q_rd):
    a tendon force F puts 0.5 F on each proximal joint and 0.25 F on each distal joint, so the distal
    phalanx stays on its preloaded stop until the proximal one is blocked and 0.25 F exceeds the 0.4 N m spring preload (F > 1.6 N m, about 440 mA). The
    two proximal joints are coupled (equal angles), as the real gear train does.
-->
<mujoco>
  <default>
    <default class="apple_robot">
      <geom contype="2" conaffinity="1" rgba="0.85 0.45 0.1 1" group="1"/>
      <joint damping="0.5" armature="0.1" limited="true"/>
    </default>
    <default class="vf2_proximal">
      <joint type="hinge" limited="true" range="0 1.5708" damping="0.02" armature="0.002"/>
    </default>
    <default class="vf2_distal">
      <joint type="hinge" limited="true" range="0 1.8" damping="0.01" armature="0.001"
             stiffness="0.2" springref="-2.0"/>
    </default>
    <default class="vf2_pad">
      <geom type="box" size="0.036 0.003 0.031" contype="2" conaffinity="1" condim="1" priority="1"
            friction="0 0 0" rgba="0.1 0.1 0.1 1" group="1"/>
    </default>
  </default>

  <tendon>
    <fixed name="vf2_closing">
      <joint joint="vf2_left_proximal" coef="0.5"/>
      <joint joint="vf2_right_proximal" coef="0.5"/>
      <joint joint="vf2_left_distal" coef="0.25"/>
      <joint joint="vf2_right_distal" coef="0.25"/>
    </fixed>
  </tendon>

  <equality>
    <joint joint1="vf2_left_proximal" joint2="vf2_right_proximal" polycoef="0 1 0 0 0"/>
  </equality>

  <actuator>
    <motor name="iiwa_joint_1" joint="iiwa_joint_1" ctrllimited="true" ctrlrange="-320 320"/>
    <motor name="iiwa_joint_2" joint="iiwa_joint_2" ctrllimited="true" ctrlrange="-320 320"/>
    <motor name="iiwa_joint_3" joint="iiwa_joint_3" ctrllimited="true" ctrlrange="-176 176"/>
    <motor name="iiwa_joint_4" joint="iiwa_joint_4" ctrllimited="true" ctrlrange="-176 176"/>
    <motor name="iiwa_joint_5" joint="iiwa_joint_5" ctrllimited="true" ctrlrange="-110 110"/>
    <motor name="iiwa_joint_6" joint="iiwa_joint_6" ctrllimited="true" ctrlrange="-40 40"/>
    <motor name="iiwa_joint_7" joint="iiwa_joint_7" ctrllimited="true" ctrlrange="-40 40"/>
    <motor name="vf2_closing" tendon="vf2_closing" ctrllimited="true" ctrlrange="-6 6"/>
  </actuator>
</mujoco>

<?xml version="1.0"?>
<!--
  OnRobot RG2 gripper, simplified, for this project's rapier3d simulation.
  Written by hand by this project from the facts collected in robot-facts.md;
  no third-party URDF or mesh was copied. See ../NOTICE.md for the source of
  every number (short names such as [RG-URCap-script], [Osaka-RG2]).

  Frame of rg2_base_link: origin on the mounting face (the face that touches the
  UR flange), z along the gripper axis pointing away from the flange, fingers
  opening along +-y. The simulator attaches rg2_base_link to the arm's tool0
  with the identity transform (no joint in this file).

  DESIGN DECISION (project lead): each finger is a PRISMATIC joint, not the real
  55 mm parallelogram linkage. A prismatic finger's force limit is exactly the
  grip force, so the commanded force can be checked against contact impulses,
  and multibody prismatic joints grasp stably in rapier. The real pads move
  about 39 mm along the gripper axis over the full stroke (robot-facts 4.2);
  this model keeps the pads at a fixed depth (TCP at z 0.18659), and the
  controller pre-opens only to the pre-grasp width, the equivalent of the
  vendor script's depth compensation.

  Joint value q = distance of a pad's inner face from the centre line, so the
  width between the pads is 2 q (0..110 mm stroke, robot-facts 4.1).
  Units: m, kg, kg m^2, N, m/s.
-->
<robot name="rg2">

  <!-- ===================== links ===================== -->

  <!-- rg2_base_link: quick-changer disc + gripper body -->
  <link name="rg2_base_link">
    <!-- inertial: 0.65 kg (URCap payload 0.7415 kg minus two 0.045 kg fingers,
         [RG-URCap-script]); CoM z 0.0541 puts the whole gripper's CoG at the
         URCap's 0.06935; inertia of the two collision primitives below filled
         with uniform density, taken about that CoM (parallel-axis theorem) -->
    <inertial>
      <origin xyz="0 0 0.0541" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.001687" ixy="0" ixz="0" iyy="0.001516" iyz="0" izz="0.000384"/>
    </inertial>
    <visual name="quick_changer">
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0355" length="0.03"/></geometry>
      <material name="rg2_silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <visual name="body">
      <origin xyz="0 0 0.089" rpy="0 0 0"/>
      <geometry><box size="0.036 0.075 0.118"/></geometry>
      <material name="rg2_body"><color rgba="0.25 0.25 0.27 1"/></material>
    </visual>
    <!-- collisions ([Osaka-RG2] base mesh as measured in robot-facts 4.2):
         quick-changer disc d 71 mm, z 0..0.03; body 36 mm (x) x 75 mm (y),
         z 0.03..0.148 (the largest of the mesh's 36-41 x 54-75 mm section) -->
    <collision name="quick_changer">
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0355" length="0.03"/></geometry>
    </collision>
    <collision name="body">
      <origin xyz="0 0 0.089" rpy="0 0 0"/>
      <geometry><box size="0.036 0.075 0.118"/></geometry>
    </collision>
  </link>

  <!-- rg2_left_finger: frame = joint frame, axes as rg2_base_link; at q = 0 the
       pad's inner face lies on the centre line y = 0 -->
  <link name="rg2_left_finger">
    <!-- inertial: 0.045 kg, pad + bar boxes filled with uniform density -->
    <inertial>
      <origin xyz="0 0.009094 0.179398" rpy="0 0 0"/>
      <mass value="0.045"/>
      <inertia ixx="1.0064e-05" ixy="0" ixz="0" iyy="1.0658e-05" iyz="9.405e-07" izz="2.406e-06"/>
    </inertial>
    <visual name="left_pad">
      <origin xyz="0 0.004 0.18659" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.030"/></geometry>
      <material name="rg2_pad"><color rgba="0.08 0.08 0.08 1"/></material>
    </visual>
    <visual name="left_finger_bar">
      <origin xyz="0 0.012 0.175295" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.05259"/></geometry>
      <material name="rg2_silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <!-- pad: 20 x 8 x 30 mm rubber fingertip, inner face at y = 0, centred on the
         URCap TCP depth z 0.18659 ([RG-URCap-script]; pad size after the
         secondary 20.2 x 29.8 mm fingertip figure, robot-facts 4.1) -->
    <collision name="left_pad">
      <origin xyz="0 0.004 0.18659" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.030"/></geometry>
    </collision>
    <!-- finger bar: behind the pad (y 0.008..0.016), from z 0.149 (1 mm below
         the body) down to the pad's bottom z 0.20159 -->
    <collision name="left_finger_bar">
      <origin xyz="0 0.012 0.175295" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.05259"/></geometry>
    </collision>
  </link>

  <!-- rg2_right_finger: mirror image of the left finger in y (frame not rotated) -->
  <link name="rg2_right_finger">
    <inertial>
      <origin xyz="0 -0.009094 0.179398" rpy="0 0 0"/>
      <mass value="0.045"/>
      <inertia ixx="1.0064e-05" ixy="0" ixz="0" iyy="1.0658e-05" iyz="-9.405e-07" izz="2.406e-06"/>
    </inertial>
    <visual name="right_pad">
      <origin xyz="0 -0.004 0.18659" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.030"/></geometry>
      <material name="rg2_pad"><color rgba="0.08 0.08 0.08 1"/></material>
    </visual>
    <visual name="right_finger_bar">
      <origin xyz="0 -0.012 0.175295" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.05259"/></geometry>
      <material name="rg2_silver"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
    <collision name="right_pad">
      <origin xyz="0 -0.004 0.18659" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.030"/></geometry>
    </collision>
    <collision name="right_finger_bar">
      <origin xyz="0 -0.012 0.175295" rpy="0 0 0"/>
      <geometry><box size="0.020 0.008 0.05259"/></geometry>
    </collision>
  </link>

  <!-- rg2_tcp: tool centre point between the pads at their centre, no body -->
  <link name="rg2_tcp"/>

  <!-- ===================== joints ===================== -->
  <!-- Finger limits: 0..0.055 m per finger = 0..110 mm width (robot-facts 4.1,
       [Osaka-RG2] rGWD range, [RG-URCap-script] clamp); effort 40 N = RG2 max
       grip force (rGFR range, URCap clamp 4..40 N); velocity 0.1 m/s is a
       placeholder: the RG2 gripping speed is NOT confirmed (robot-facts 8). -->

  <joint name="rg2_left_finger_joint" type="prismatic">
    <parent link="rg2_base_link"/>
    <child link="rg2_left_finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.055" effort="40" velocity="0.1"/>
  </joint>

  <!-- right finger mirrors the left one: axis -y, same q -->
  <joint name="rg2_right_finger_joint" type="prismatic">
    <parent link="rg2_base_link"/>
    <child link="rg2_right_finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.055" effort="40" velocity="0.1"/>
    <mimic joint="rg2_left_finger_joint" multiplier="1" offset="0"/>
  </joint>

  <!-- TCP: URCap set_tcp z 0.18659 from the flange ([RG-URCap-script]) -->
  <joint name="rg2_tcp_joint" type="fixed">
    <parent link="rg2_base_link"/>
    <child link="rg2_tcp"/>
    <origin xyz="0 0 0.18659" rpy="0 0 0"/>
  </joint>

</robot>

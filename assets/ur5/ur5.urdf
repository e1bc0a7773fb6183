<?xml version="1.0"?>
<!--
  UR5 (CB3, "UR5 serie 3") for this project's rapier3d simulation.
  Written by hand by this project from the facts collected in robot-facts.md;
  no third-party URDF, xacro or mesh was copied. See ../NOTICE.md for the
  source of every number (short names such as [ROS2], [UR-CB3-manual]).

  Layout: ROS-Industrial names, current [ROS1] melodic / [ROS2] layout
  (robot-facts 1.2), with exact 0 and pi/2 instead of the calibration artefacts.
  Frames:
    base      = DH frame 0 (UR controller "Base"), FK base -> tool0 = DH T_0^6
    base_link = base rotated by pi about z (REP-103, x forward)
    tool0     = wrist_3_link = DH frame 6 (z out of the flange)
    flange    = x out of the flange (ROS-Industrial convention)
  Geometry: standard primitives only, in each link's own frame (joint axis = z),
  sized from the [ROS2] mesh measurements in robot-facts 3. Visuals repeat the
  collision primitives.
  Units: m, kg, kg m^2, rad, rad/s, N m.
-->
<robot name="ur5">

  <!-- ===================== links ===================== -->

  <!-- base_link: REP-103 frame of the base, no body of its own [ROS1]/[ROS2] -->
  <link name="base_link"/>

  <!-- base_link_inertia: the base body; coincides with base (= DH frame 0) -->
  <link name="base_link_inertia">
    <!-- inertial: 4.0 kg cylinder r 0.06 l 0.05 at the origin [ROS2] -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00443333" ixy="0" ixz="0" iyy="0.00443333" iyz="0" izz="0.0072"/>
    </inertial>
    <!-- visuals: same primitives as the collisions below -->
    <visual name="base_ring">
      <origin xyz="0 0 0.0083" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0735" length="0.0166"/></geometry>
      <material name="ur_grey"><color rgba="0.70 0.72 0.75 1"/></material>
    </visual>
    <visual name="base_neck">
      <origin xyz="0 0 0.0203" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.0074"/></geometry>
      <material name="ur_grey"><color rgba="0.70 0.72 0.75 1"/></material>
    </visual>
    <visual name="base_connector">
      <origin xyz="0 0.09175 0.009" rpy="0 0 0"/>
      <geometry><box size="0.010 0.0365 0.010"/></geometry>
      <material name="ur_dark"><color rgba="0.20 0.20 0.22 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): base ring r 0.0735, z 0..0.0166; neck r 0.058,
         z 0.0166..0.024; cable connector out to y +0.110 (= -y of base_link) for
         z 0.004..0.014, taken 0.010 wide in x (assumed round, as tall as wide) -->
    <collision name="base_ring">
      <origin xyz="0 0 0.0083" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0735" length="0.0166"/></geometry>
    </collision>
    <collision name="base_neck">
      <origin xyz="0 0 0.0203" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.0074"/></geometry>
    </collision>
    <collision name="base_connector">
      <origin xyz="0 0.09175 0.009" rpy="0 0 0"/>
      <geometry><box size="0.010 0.0365 0.010"/></geometry>
    </collision>
  </link>

  <!-- shoulder_link: origin on the pan axis, 0.089159 above the base face -->
  <link name="shoulder_link">
    <!-- inertial: 3.7 kg, CoM and diagonal tensor [ROS2] -->
    <inertial>
      <origin xyz="0 -0.00193 -0.02561" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.014972358" ixy="0" ixz="0" iyy="0.014972358" iyz="0" izz="0.01040625"/>
    </inertial>
    <visual name="shoulder_pan_housing">
      <origin xyz="0 0 0.00165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.059" length="0.1337"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="shoulder_lift_housing">
      <origin xyz="0 -0.03525 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.058" length="0.0705"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): pan housing r 0.059, z -0.0652..0.0685;
         lift-motor housing along y, r 0.058, kept only for y -0.0705..0 (its
         +y half lies inside the pan housing's round) -->
    <collision name="shoulder_pan_housing">
      <origin xyz="0 0 0.00165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.059" length="0.1337"/></geometry>
    </collision>
    <collision name="shoulder_lift_housing">
      <origin xyz="0 -0.03525 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.058" length="0.0705"/></geometry>
    </collision>
  </link>

  <!-- upper_arm_link: origin on the lift axis (z), elbow axis at x = -0.425 -->
  <link name="upper_arm_link">
    <!-- inertial: 8.393 kg, CoM, rpy (0 pi/2 0) and tensor [ROS2] -->
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 1.5707963267948966 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.133885835" ixy="0" ixz="0" iyy="0.133885835" iyz="0" izz="0.0151074"/>
    </inertial>
    <visual name="upper_arm_shoulder_housing">
      <origin xyz="0 0 0.13755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0595" length="0.1337"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="upper_arm_elbow_housing">
      <origin xyz="-0.425 0 0.13755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0595" length="0.1337"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="upper_arm_tube">
      <origin xyz="-0.2125 0 0.13585" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.050" length="0.425"/></geometry>
      <material name="ur_grey"><color rgba="0.70 0.72 0.75 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): two end housings r 0.0595, z 0.0707..0.2044;
         tube r 0.050 on the line z = 0.13585, x -0.365..-0.06 in the mesh, here
         run from axis to axis (x -0.425..0, hidden inside the housings) -->
    <collision name="upper_arm_shoulder_housing">
      <origin xyz="0 0 0.13755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0595" length="0.1337"/></geometry>
    </collision>
    <collision name="upper_arm_elbow_housing">
      <origin xyz="-0.425 0 0.13755" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0595" length="0.1337"/></geometry>
    </collision>
    <collision name="upper_arm_tube">
      <origin xyz="-0.2125 0 0.13585" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.050" length="0.425"/></geometry>
    </collision>
  </link>

  <!-- forearm_link: origin on the elbow axis (z), wrist-1 axis at x = -0.39225 -->
  <link name="forearm_link">
    <!-- inertial: 2.33 kg, CoM, rpy (0 pi/2 0) and tensor [ROS2] -->
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 1.5707963267948966 0"/>
      <mass value="2.33"/>
      <inertia ixx="0.031216804" ixy="0" ixz="0" iyy="0.031216804" iyz="0" izz="0.004095"/>
    </inertial>
    <visual name="forearm_elbow_housing">
      <origin xyz="0 0 0.053" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.036"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="forearm_elbow_dome">
      <origin xyz="0 0 0.0242" rpy="0 0 0"/>
      <geometry><sphere radius="0.0468"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="forearm_tube">
      <origin xyz="-0.196125 0 0.0165" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.0375" length="0.39225"/></geometry>
      <material name="ur_grey"><color rgba="0.70 0.72 0.75 1"/></material>
    </visual>
    <visual name="forearm_wrist1_housing">
      <origin xyz="-0.39225 0 0.01165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0387" length="0.1047"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): elbow housing r 0.058, z 0.035..0.071; its
         rounded lower end (tapering to r ~0.03 at z -0.02) as a sphere r 0.0468
         at z 0.0242 (spans z -0.0226..0.071); tube r 0.0375 on z = 0.0165,
         x -0.33..-0.06 in the mesh, here run from axis to axis (x -0.39225..0);
         wrist-1 housing (lower part) r 0.0387, z -0.0407..0.064 -->
    <collision name="forearm_elbow_housing">
      <origin xyz="0 0 0.053" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.036"/></geometry>
    </collision>
    <collision name="forearm_elbow_dome">
      <origin xyz="0 0 0.0242" rpy="0 0 0"/>
      <geometry><sphere radius="0.0468"/></geometry>
    </collision>
    <collision name="forearm_tube">
      <origin xyz="-0.196125 0 0.0165" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.0375" length="0.39225"/></geometry>
    </collision>
    <collision name="forearm_wrist1_housing">
      <origin xyz="-0.39225 0 0.01165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0387" length="0.1047"/></geometry>
    </collision>
  </link>

  <!-- wrist_1_link: origin at the wrist-1 / wrist-2 axis intersection;
       z = wrist-1 axis, wrist-2 axis along y -->
  <link name="wrist_1_link">
    <!-- inertial: 1.219 kg, CoM and tensor [ROS2] -->
    <inertial>
      <origin xyz="0 -0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.002013890" ixy="0" ixz="0" iyy="0.002013890" iyz="0" izz="0.0021942"/>
    </inertial>
    <visual name="wrist1_housing">
      <origin xyz="0 0 -0.02275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0455"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="wrist2_housing">
      <origin xyz="0 0.00485 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0387" length="0.1047"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): wrist-1 housing (upper part) r 0.0375, kept
         for z -0.0455..0 (above z 0 the mesh is the wrist-2 housing's round, top
         at 0.0394); wrist-2 housing along y, r 0.0387, y -0.0475..0.0572 -->
    <collision name="wrist1_housing">
      <origin xyz="0 0 -0.02275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0455"/></geometry>
    </collision>
    <collision name="wrist2_housing">
      <origin xyz="0 0.00485 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0387" length="0.1047"/></geometry>
    </collision>
  </link>

  <!-- wrist_2_link: origin at the wrist-2 / wrist-3 axis intersection;
       z = wrist-2 axis, wrist-3 axis along +y -->
  <link name="wrist_2_link">
    <!-- inertial: 1.219 kg, CoM and tensor [ROS2] -->
    <inertial>
      <origin xyz="0 0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.001831040" ixy="0" ixz="0" iyy="0.001831040" iyz="0" izz="0.0021942"/>
    </inertial>
    <visual name="wrist2_housing">
      <origin xyz="0 0 -0.02295" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0459"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="wrist3_housing">
      <origin xyz="0 -0.00485 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0387" length="0.1047"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): r 0.0375 along z, kept for z -0.0459..0
         (above z 0 the mesh is the wrist-3 housing's round, top at 0.0384);
         r 0.0387 along y, y -0.0572..0.0475 -->
    <collision name="wrist2_housing">
      <origin xyz="0 0 -0.02295" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0459"/></geometry>
    </collision>
    <collision name="wrist3_housing">
      <origin xyz="0 -0.00485 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0387" length="0.1047"/></geometry>
    </collision>
  </link>

  <!-- wrist_3_link: = tool0 = DH frame 6, origin on the flange face, z out -->
  <link name="wrist_3_link">
    <!-- inertial: 0.1879 kg, CoM and tensor [ROS2] -->
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.0624758e-05" ixy="0" ixz="0" iyy="8.0624758e-05" iyz="0" izz="0.0001321172"/>
    </inertial>
    <visual name="wrist3_body">
      <origin xyz="0 0 -0.02055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0279"/></geometry>
      <material name="ur_blue"><color rgba="0.55 0.70 0.85 1"/></material>
    </visual>
    <visual name="tool_flange">
      <origin xyz="0 0 -0.0033" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0315" length="0.0066"/></geometry>
      <material name="ur_dark"><color rgba="0.20 0.20 0.22 1"/></material>
    </visual>
    <!-- collisions (robot-facts 3): body r 0.0375, z -0.0345..-0.0066; tool
         flange r 0.0315, z -0.0066..0 (the r 0.043 connector bump near z -0.02
         is left out, 5.5 mm) -->
    <collision name="wrist3_body">
      <origin xyz="0 0 -0.02055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.0279"/></geometry>
    </collision>
    <collision name="tool_flange">
      <origin xyz="0 0 -0.0033" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0315" length="0.0066"/></geometry>
    </collision>
  </link>

  <!-- frame links, no body: base (= DH frame 0), flange (x out), tool0 (z out) -->
  <link name="base"/>
  <link name="flange"/>
  <link name="tool0"/>

  <!-- ===================== joints ===================== -->
  <!-- Origins: robot-facts 1.2 table ([ROS1]/[ROS2] default_kinematics.yaml +
       ur_macro.xacro), exact 0 and pi/2. Values equal the series-3 DH table
       ([UR-CB3-manual]): d1 0.089159, a2 -0.425, a3 -0.39225, d4 0.10915,
       d5 0.09465, d6 0.0823. Limits: robot-facts 2.4 ([ROS1]/[ROS2]
       joint_limits.yaml): +-2pi (elbow +-pi), pi rad/s, 150/150/150/28/28/28 N m. -->

  <!-- base_link -> base_link_inertia: Rz(pi), so the chain is built on DH frame 0 -->
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>

  <!-- elbow limited to +-pi on purpose (robot-facts 2.4, universal_robot issue #265) -->
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/>
  </joint>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 0" rpy="1.5707963267948966 3.141592653589793 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>

  <!-- base_link -> base: Rz(pi); base is the UR controller's Base frame -->
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>

  <!-- wrist_3_link -> flange: x out of the flange -->
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>

  <!-- flange -> tool0: back to z out of the flange (flange + tool0 rotations = identity) -->
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>

</robot>

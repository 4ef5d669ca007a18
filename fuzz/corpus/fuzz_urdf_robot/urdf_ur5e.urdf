<?xml version="1.0"?>
<!--
  UR5e-class 6-DOF arm, kinematics, collision geometry and approximate
  inertials, written for tvcbf from Universal Robots' published standard DH
  parameters of the UR5e (../shared/reference/facts.md section 4). This is
  not Universal Robots' ur_description: the link frames are the DH-derived
  ones below, the base is the DH base frame (at the home pose the arm reaches
  along -x), and there are no visual meshes.

  Standard DH (theta_i is joint i), frame i from frame i-1:
    T_i = Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)

    joint   a (m)      d (m)     alpha (rad)
      1     0          0.1625     pi/2
      2    -0.425      0          0
      3    -0.3922     0          0
      4     0          0.1333     pi/2
      5     0          0.0997    -pi/2
      6     0          0.0996     0

  Conversion to URDF (every joint turns about its own z). Regrouping the
  product T_1 ... T_6 as
    [Trans_z(d_1) Rot_z(theta_1)] [Trans_x(a_1) Rot_x(alpha_1) Trans_z(d_2) Rot_z(theta_2)] ...
      [Trans_x(a_5) Rot_x(alpha_5) Trans_z(d_6) Rot_z(theta_6)] [Trans_x(a_6) Rot_x(alpha_6)]
  (Rot_z and Trans_z commute), joint i's origin is the fixed part of DH row
  i-1 followed by d_i:
    origin_i = Trans_x(a_{i-1}) Rot_x(alpha_{i-1}) Trans_z(d_i)      (a_0 = alpha_0 = 0)
    xyz = (a_{i-1}, -d_i sin(alpha_{i-1}), d_i cos(alpha_{i-1})),  rpy = (alpha_{i-1}, 0, 0),  axis z,
  and the fixed ur5e_tool0 = Trans_x(a_6) Rot_x(alpha_6) = identity: tool0 is
  DH frame 6 (the tool flange, z out of the flange). Link i's frame
  (ur5e_link<i>) is therefore DH frame i-1 turned by theta_i and moved d_i
  along joint i's axis (its origin on joint i's axis), not DH frame i; the
  product reaches DH frame 6 exactly (serial_chain_test checks both against
  the DH product and against KDL). At the home pose
  q = (0, -pi/2, pi/2, -pi/2, -pi/2, 0) tool0 is at (-0.4919, -0.1333, 0.4879)
  with its z axis pointing down.

  Joint limits: +-2 pi on every joint (the elbow is commonly limited to +-pi
  in software; not here), velocity pi rad/s (180 deg/s), efforts 150, 150,
  150, 28, 28, 28 Nm. No acceleration limit is given.

  Collision elements: on links 1 to 5 a capsule written the franka way, a
  <cylinder radius="r" length="L"> plus two <sphere radius="r"> centred on its
  end caps (same origin rotation; sphere centres at the cylinder origin
  +- L/2 along the cylinder z axis), named <part>, <part>_cap0 (at -L/2),
  <part>_cap1 (at +L/2). Sizes and placements are plausible coverings of the
  link bodies, not Universal Robots' geometry; the tubes are offset along the
  joint axes like the real arm's (upper arm 0.138 m, forearm 0.007 m):

    link          part       radius   cylinder length, axis, centre (link frame)
    ur5e_link1    shoulder   0.06     0.138 along -y (joint 2 axis), (0, -0.069, 0)
    ur5e_link2    upper_arm  0.06     0.425 along x (shoulder to elbow), (-0.2125, 0, 0.138)
    ur5e_link3    forearm    0.05     0.3922 along x (elbow to wrist 1), (-0.1961, 0, 0.007)
    ur5e_link4    wrist1     0.045    0.1263 along z (joint 4 axis), (0, 0, -0.06315)
    ur5e_link5    wrist2     0.045    0.0997 along z (joint 5 axis), (0, 0, -0.04985)
    ur5e_link6    wrist3     mesh meshes/wrist3.stl (relative to this file): a closed
                             48-segment housing, radius 0.045, z -0.095 to -0.005,
                             and flange disk, radius 0.0315, z -0.005 to 0; made by
                             scripts/make_ur5e_meshes.py

  The base carries no collision element (it cannot move; like the FR3's links
  0 to 2).

  Inertials are plausible approximations, NOT identified parameters: each
  link is a solid cylinder (the collision cylinder's radius and length, about
  its centre; base: radius 0.075 m, 0.1625 m tall) with the link masses of
  facts.md (base 4.0, links 1 to 6: 3.761, 8.058, 2.846, 1.370, 1.300,
  0.365 kg). Good enough for gravity-scale dynamics (the MuJoCo plant), not
  for torque control of a real robot.
-->
<robot name="ur5e">

  <!-- The base (no collision element: it cannot move). -->
  <link name="ur5e_base_link">
    <inertial>
      <origin xyz="0 0 0.08125" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0144271" ixy="0" ixz="0" iyy="0.0144271" iyz="0" izz="0.01125"/>
    </inertial>
  </link>

  <joint name="ur5e_joint1" type="revolute">
    <parent link="ur5e_base_link"/>
    <child link="ur5e_link1"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <!-- Shoulder: turns with joint 1. -->
  <link name="ur5e_link1">
    <inertial>
      <origin xyz="0 -0.069 0" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.00935361" ixy="0" ixz="0" iyy="0.0067698" iyz="0" izz="0.00935361"/>
    </inertial>
    <collision name="shoulder">
      <origin xyz="0 -0.069 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.138"/></geometry>
    </collision>
    <collision name="shoulder_cap0">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision name="shoulder_cap1">
      <origin xyz="0 -0.138 0" rpy="1.5707963267948966 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="ur5e_joint2" type="revolute">
    <parent link="ur5e_link1"/>
    <child link="ur5e_link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <!-- Upper arm. -->
  <link name="ur5e_link2">
    <inertial>
      <origin xyz="-0.2125 0 0.138" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0145044" ixy="0" ixz="0" iyy="0.128542" iyz="0" izz="0.128542"/>
    </inertial>
    <collision name="upper_arm">
      <origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.425"/></geometry>
    </collision>
    <collision name="upper_arm_cap0">
      <origin xyz="-0.425 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision name="upper_arm_cap1">
      <origin xyz="0 0 0.138" rpy="0 1.5707963267948966 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="ur5e_joint3" type="revolute">
    <parent link="ur5e_link2"/>
    <child link="ur5e_link3"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>

  <!-- Forearm. -->
  <link name="ur5e_link3">
    <inertial>
      <origin xyz="-0.1961 0 0.007" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0035575" ixy="0" ixz="0" iyy="0.0382599" iyz="0" izz="0.0382599"/>
    </inertial>
    <collision name="forearm">
      <origin xyz="-0.1961 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.3922"/></geometry>
    </collision>
    <collision name="forearm_cap0">
      <origin xyz="-0.3922 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision name="forearm_cap1">
      <origin xyz="0 0 0.007" rpy="0 1.5707963267948966 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <joint name="ur5e_joint4" type="revolute">
    <parent link="ur5e_link3"/>
    <child link="ur5e_link4"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <!-- Wrist 1. -->
  <link name="ur5e_link4">
    <inertial>
      <origin xyz="0 0 -0.06315" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00251471" ixy="0" ixz="0" iyy="0.00251471" iyz="0" izz="0.00138713"/>
    </inertial>
    <collision name="wrist1">
      <origin xyz="0 0 -0.06315" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1263"/></geometry>
    </collision>
    <collision name="wrist1_cap0">
      <origin xyz="0 0 -0.1263" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision name="wrist1_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="ur5e_joint5" type="revolute">
    <parent link="ur5e_link4"/>
    <child link="ur5e_link5"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <!-- Wrist 2. -->
  <link name="ur5e_link5">
    <inertial>
      <origin xyz="0 0 -0.04985" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00173497" ixy="0" ixz="0" iyy="0.00173497" iyz="0" izz="0.00131625"/>
    </inertial>
    <collision name="wrist2">
      <origin xyz="0 0 -0.04985" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0997"/></geometry>
    </collision>
    <collision name="wrist2_cap0">
      <origin xyz="0 0 -0.0997" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
    <collision name="wrist2_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>

  <joint name="ur5e_joint6" type="revolute">
    <parent link="ur5e_link5"/>
    <child link="ur5e_link6"/>
    <origin xyz="0 0.0996 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>

  <!-- Wrist 3, up to the tool flange (its face is at z = 0). -->
  <link name="ur5e_link6">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.000431156" ixy="0" ixz="0" iyy="0.000431156" iyz="0" izz="0.000369562"/>
    </inertial>
    <collision name="wrist3">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/wrist3.stl"/></geometry>
    </collision>
  </link>

  <!-- The tool flange: DH frame 6 (Trans_x(a_6) Rot_x(alpha_6) = identity). -->
  <joint name="ur5e_tool0_joint" type="fixed">
    <parent link="ur5e_link6"/>
    <child link="ur5e_tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="ur5e_tool0"/>

</robot>

<?xml version="1.0"?>
<!--
  Franka Research 3, kinematics, collision primitives and approximate
  inertials, written for tvcbf from the modified (Craig) DH table of the FR3
  (identical to the Panda, no theta offsets; ../shared/reference/facts.md
  section 3). No meshes.

  Modified DH, frame i from frame i-1:
    T_i = Rot_x(alpha_i) Trans_x(a_i) Rot_z(theta_i) Trans_z(d_i)
  so joint i's URDF origin is
    xyz = (a_i, -d_i sin(alpha_i), d_i cos(alpha_i)),  rpy = (alpha_i, 0, 0),  axis z.

    joint   a (m)     d (m)    alpha (rad)
      1     0         0.333     0
      2     0         0        -pi/2
      3     0         0.316     pi/2
      4     0.0825    0         pi/2
      5    -0.0825    0.384    -pi/2
      6     0         0         pi/2
      7     0.088     0         pi/2
    flange  0         0.107     0          (fr3_link8, fixed)
  fr3_hand is the flange rotated -pi/4 about z; fr3_hand_tcp is 0.1034 m further
  along the hand z axis.

  Joint limits: the "rectangular" set (what the paper's authors used in their
  robot description) is the default below; effort = tau_max. The full
  (non-rectangular envelope) limits, for reference:

    joint             1        2        3        4        5        6        7
    lower (full)   -2.7437  -1.7837  -2.9007  -3.0421  -2.8065   0.5445  -3.0159
    upper (full)    2.7437   1.7837   2.9007  -0.1518   2.8065   4.5169   3.0159
    velocity (full) 2.62     2.62     2.62     2.62     5.26     4.18     5.26
    acceleration    10       10       10       10       10       10       10   (rad/s^2, all sets)

  Collision elements: exactly the primitives of collision.yaml (the paper's
  authors' six capsules and the hand sphere, facts.md section 3), on the same
  links and under the same names, written the franka way. A capsule of radius
  r whose segment of length L lies along the link z axis, centred at p, is a
  <cylinder radius="r" length="L"> at origin xyz = p, rpy = 0 (the URDF
  cylinder axis is its z) named after the primitive, plus two
  <sphere radius="r"> at p -+ (0, 0, L/2) named <name>_cap0 and <name>_cap1:

    name      link       radius  length  centre p
    link3     fr3_link3  0.09    0.15    (0, 0, -0.145)
    link4     fr3_link4  0.09    0.12    (0, 0, 0)
    link5_a   fr3_link5  0.09    0.10    (0, 0, -0.26)
    link5_b   fr3_link5  0.055   0.14    (0, 0.08, -0.13)
    link6     fr3_link6  0.08    0.06    (0, 0, -0.03)
    link7     fr3_link7  0.07    0.14    (0, 0, 0.01)
    hand      fr3_hand   0.12    sphere  (0, 0, 0.04)

  Links 0 to 2, the flange and the TCP carry none. Keep them equal to
  collision.yaml's when either changes.

  Inertials are plausible approximations (solid cylinders / a box about a
  guessed centre of mass), NOT identified parameters: good enough for
  gravity-scale dynamics tests, not for torque control of the real robot.
-->
<robot name="fr3">

  <link name="fr3_link0">
    <inertial>
      <origin xyz="-0.03 0 0.07" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.016075" ixy="0" ixz="0" iyy="0.016075" iyz="0" izz="0.01215"/>
    </inertial>
  </link>

  <joint name="fr3_joint1" type="revolute">
    <parent link="fr3_link0"/>
    <child link="fr3_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.3093" upper="2.3093" velocity="2.0" effort="87"/>
  </joint>

  <link name="fr3_link1">
    <inertial>
      <origin xyz="0 -0.03 -0.08" rpy="0 0 0"/>
      <mass value="2.9"/>
      <inertia ixx="0.0186567" ixy="0" ixz="0" iyy="0.0186567" iyz="0" izz="0.007105"/>
    </inertial>
  </link>

  <joint name="fr3_joint2" type="revolute">
    <parent link="fr3_link1"/>
    <child link="fr3_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5133" upper="1.5133" velocity="1.0" effort="87"/>
  </joint>

  <link name="fr3_link2">
    <inertial>
      <origin xyz="0 -0.07 0.03" rpy="0 0 0"/>
      <mass value="2.9"/>
      <inertia ixx="0.0132192" ixy="0" ixz="0" iyy="0.007105" iyz="0" izz="0.0132192"/>
    </inertial>
  </link>

  <joint name="fr3_joint3" type="revolute">
    <parent link="fr3_link2"/>
    <child link="fr3_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4937" upper="2.4937" velocity="1.5" effort="87"/>
  </joint>

  <link name="fr3_link3">
    <inertial>
      <origin xyz="0.03 0.02 -0.1" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.01544" ixy="0" ixz="0" iyy="0.01544" iyz="0" izz="0.00588"/>
    </inertial>
    <collision name="link3">
      <origin xyz="0 0 -0.145" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.15"/></geometry>
    </collision>
    <collision name="link3_cap0">
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="link3_cap1">
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
  </link>

  <joint name="fr3_joint4" type="revolute">
    <parent link="fr3_link3"/>
    <child link="fr3_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7478" upper="-0.4461" velocity="1.25" effort="87"/>
  </joint>

  <link name="fr3_link4">
    <inertial>
      <origin xyz="-0.04 0.05 0" rpy="0 0 0"/>
      <mass value="2.4"/>
      <inertia ixx="0.01094" ixy="0" ixz="0" iyy="0.01094" iyz="0" izz="0.00588"/>
    </inertial>
    <collision name="link4">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.12"/></geometry>
    </collision>
    <collision name="link4_cap0">
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="link4_cap1">
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
  </link>

  <joint name="fr3_joint5" type="revolute">
    <parent link="fr3_link4"/>
    <child link="fr3_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4800" upper="2.4800" velocity="3.0" effort="12"/>
  </joint>

  <link name="fr3_link5">
    <inertial>
      <origin xyz="0 0.04 -0.11" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.022685" ixy="0" ixz="0" iyy="0.022685" iyz="0" izz="0.00637"/>
    </inertial>
    <collision name="link5_a">
      <origin xyz="0 0 -0.26" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1"/></geometry>
    </collision>
    <collision name="link5_a_cap0">
      <origin xyz="0 0 -0.31" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="link5_a_cap1">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.09"/></geometry>
    </collision>
    <collision name="link5_b">
      <origin xyz="0 0.08 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.14"/></geometry>
    </collision>
    <collision name="link5_b_cap0">
      <origin xyz="0 0.08 -0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
    <collision name="link5_b_cap1">
      <origin xyz="0 0.08 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>

  <joint name="fr3_joint6" type="revolute">
    <parent link="fr3_link5"/>
    <child link="fr3_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8521" upper="4.2094" velocity="1.5" effort="12"/>
  </joint>

  <link name="fr3_link6">
    <inertial>
      <origin xyz="0.05 0 -0.01" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00336" ixy="0" ixz="0" iyy="0.00336" iyz="0" izz="0.00288"/>
    </inertial>
    <collision name="link6">
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
    </collision>
    <collision name="link6_cap0">
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.08"/></geometry>
    </collision>
    <collision name="link6_cap1">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.08"/></geometry>
    </collision>
  </link>

  <joint name="fr3_joint7" type="revolute">
    <parent link="fr3_link6"/>
    <child link="fr3_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6895" upper="2.6895" velocity="3.0" effort="12"/>
  </joint>

  <link name="fr3_link7">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.00158083" ixy="0" ixz="0" iyy="0.00158083" iyz="0" izz="0.000875"/>
    </inertial>
    <collision name="link7">
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
    </collision>
    <collision name="link7_cap0">
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
    <collision name="link7_cap1">
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>

  <!-- The flange. -->
  <joint name="fr3_joint8" type="fixed">
    <parent link="fr3_link7"/>
    <child link="fr3_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <link name="fr3_link8"/>

  <!-- The hand (no fingers): the flange rotated -pi/4 about z. -->
  <joint name="fr3_hand_joint" type="fixed">
    <parent link="fr3_link8"/>
    <child link="fr3_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <link name="fr3_hand">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.00282267" ixy="0" ixz="0" iyy="0.000608333" iyz="0" izz="0.00265233"/>
    </inertial>
    <collision name="hand">
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><sphere radius="0.12"/></geometry>
    </collision>
  </link>

  <!-- The tool centre point, 0.1034 m along the hand z axis. -->
  <joint name="fr3_hand_tcp_joint" type="fixed">
    <parent link="fr3_hand"/>
    <child link="fr3_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>

  <link name="fr3_hand_tcp"/>

</robot>

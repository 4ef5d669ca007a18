<robot name="toy">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/></joint>
  <link name="l1">
    <collision name="ball"><origin xyz="0 0 0.2"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
    <collision name="tube"><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
    <collision name="pill"><geometry><capsule radius="0.02" length="0.1"/></geometry></collision></link>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/></joint>
  <link name="l2">
    <collision name="cube"><origin xyz="0 0 0.1"/><geometry><mesh filename="cube.obj" scale="0.1 0.1 0.1"/></geometry></collision>
    <collision><geometry><mesh filename="cube.stl" scale="0.1 0.2 0.3"/></geometry></collision>
    <collision><geometry><mesh filename="cube_ascii.stl"/></geometry></collision>
    <collision><geometry><mesh filename="cube_cm.dae"/></geometry></collision>
    <collision><geometry><mesh filename="package://meshes/wrist3.stl"/></geometry></collision></link>
</robot>

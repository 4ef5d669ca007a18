<?xml version="1.0"?>
<!-- malformed: a link's collision mesh does not exist -->
<robot name="one_joint">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="10"/>
  </joint>
  <link name="arm">
    <collision name="shell"><geometry><mesh filename="meshes/shell.stl"/></geometry></collision>
  </link>
</robot>

<robot name="c"><link name="base"/><link name="l1"/><link name="l2"/>
<joint name="j1" type="fixed"><parent link="base"/><child link="l1"/></joint>
<joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/></joint>
<joint name="j3" type="fixed"><parent link="l2"/><child link="l1"/></joint>
</robot>

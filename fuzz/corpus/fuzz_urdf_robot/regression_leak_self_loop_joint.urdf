<robot name="r"><link name="base"/><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="a"/></joint></robot>

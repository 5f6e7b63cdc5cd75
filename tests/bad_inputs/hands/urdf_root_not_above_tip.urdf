<?xml version="1.0"?>
<robot name="pinch">
  <link name="base"/>
  <joint name="mount" type="fixed">
    <parent link="base"/><child link="palm"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
  </joint>
  <link name="palm">
    <collision><origin xyz="0 0 -2"/><geometry><box size="30 30 4"/></geometry></collision>
  </link>
  <joint name="slide_l" type="prismatic">
    <parent link="palm"/><child link="left"/>
    <origin xyz="0 0 20"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="20" effort="1" velocity="1"/>
  </joint>
  <link name="left">
    <collision><geometry><box size="2 6 6"/></geometry></collision>
  </link>
  <joint name="slide_r" type="prismatic">
    <parent link="palm"/><child link="right"/>
    <origin xyz="0 0 20"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="20" effort="1" velocity="1"/>
    <mimic joint="slide_l" multiplier="1" offset="0"/>
  </joint>
  <link name="right">
    <collision><geometry><box size="2 6 6"/></geometry></collision>
  </link>
</robot>

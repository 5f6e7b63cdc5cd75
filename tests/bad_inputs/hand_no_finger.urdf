<?xml version="1.0"?>
<!-- A hand without collision geometry: no link can be a fingertip. -->
<robot name="bare">
  <link name="palm"/>
  <link name="finger"/>
  <joint name="hinge" type="revolute">
    <parent link="palm"/>
    <child link="finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5" effort="1" velocity="1"/>
  </joint>
</robot>

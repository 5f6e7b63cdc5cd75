<?xml version="1.0"?>
<!-- The three-fingered hand of Zheng and Qian's examples: a palm at the end of an axle and three
     fingers hinged around it at radius R = 10, 120 degrees apart, each a link of length L = 60
     ending in a fingertip ball of radius 5. Lengths in mm (the bulb scenario's unit), angles in
     rad. The palm link's frame is the hand frame: z along the axle, toward the object. -->
<robot name="three_finger_hand">
  <link name="palm_link"/>
  <joint name="f1_hinge" type="revolute">
    <parent link="palm_link"/>
    <child link="f1_link"/>
    <origin xyz="10.0 0.0 0" rpy="0 0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5707963267948966" effort="10" velocity="1"/>
  </joint>
  <link name="f1_link">
    <collision>
      <origin xyz="0 0 60" rpy="0 0 0"/>
      <geometry><sphere radius="5"/></geometry>
    </collision>
  </link>
  <joint name="f2_hinge" type="revolute">
    <parent link="palm_link"/>
    <child link="f2_link"/>
    <origin xyz="-4.999999999999998 8.660254037844387 0" rpy="0 0 2.0943951023931953"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5707963267948966" effort="10" velocity="1"/>
  </joint>
  <link name="f2_link">
    <collision>
      <origin xyz="0 0 60" rpy="0 0 0"/>
      <geometry><sphere radius="5"/></geometry>
    </collision>
  </link>
  <joint name="f3_hinge" type="revolute">
    <parent link="palm_link"/>
    <child link="f3_link"/>
    <origin xyz="-5.000000000000004 -8.660254037844384 0" rpy="0 0 4.1887902047863905"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5707963267948966" effort="10" velocity="1"/>
  </joint>
  <link name="f3_link">
    <collision>
      <origin xyz="0 0 60" rpy="0 0 0"/>
      <geometry><sphere radius="5"/></geometry>
    </collision>
  </link>
</robot>

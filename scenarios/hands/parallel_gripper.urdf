<?xml version="1.0"?>
<!-- A parallel-jaw gripper with the proportions of common two-finger research grippers: a palm
     block 200 x 60 x 50 mm, two fingers 50 mm long sliding 0-40 mm each along y (one follows the
     other through <mimic>), each ending in a fixed rubber pad 20 x 4 x 20 mm on its inner face.
     Lengths in m. The hand link's origin is at the middle of the palm's back face; z points from
     the palm toward the fingertips. -->
<robot name="parallel_gripper">
  <link name="hand_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.06 0.2 0.05"/></geometry>
    </collision>
  </link>

  <joint name="finger_joint1" type="prismatic">
    <parent link="hand_link"/>
    <child link="left_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="70" velocity="0.05"/>
  </joint>
  <link name="left_finger">
    <collision>
      <origin xyz="0 0.008 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>
  <joint name="left_pad_mount" type="fixed">
    <parent link="left_finger"/>
    <child link="left_pad"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
  </joint>
  <link name="left_pad">
    <collision>
      <geometry><box size="0.02 0.004 0.02"/></geometry>
    </collision>
  </link>

  <joint name="finger_joint2" type="prismatic">
    <parent link="hand_link"/>
    <child link="right_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="70" velocity="0.05"/>
    <mimic joint="finger_joint1" multiplier="1" offset="0"/>
  </joint>
  <link name="right_finger">
    <collision>
      <origin xyz="0 -0.008 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>
  <joint name="right_pad_mount" type="fixed">
    <parent link="right_finger"/>
    <child link="right_pad"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
  </joint>
  <link name="right_pad">
    <collision>
      <geometry><box size="0.02 0.004 0.02"/></geometry>
    </collision>
  </link>
</robot>

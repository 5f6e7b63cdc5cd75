<?xml version="1.0"?>
<!-- Two copies of the parallel gripper on one torso: which is the hand? -->
<robot name="two_grippers"><link name="torso"/>
  <link name="left_arm_hand_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.06 0.2 0.05"/></geometry>
    </collision>
  </link>

  <joint name="left_arm_finger_joint1" type="prismatic">
    <parent link="left_arm_hand_link"/>
    <child link="left_arm_left_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="70" velocity="0.05"/>
  </joint>
  <link name="left_arm_left_finger">
    <collision>
      <origin xyz="0 0.008 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>
  <joint name="left_arm_left_pad_mount" type="fixed">
    <parent link="left_arm_left_finger"/>
    <child link="left_arm_left_pad"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
  </joint>
  <link name="left_arm_left_pad">
    <collision>
      <geometry><box size="0.02 0.004 0.02"/></geometry>
    </collision>
  </link>

  <joint name="left_arm_finger_joint2" type="prismatic">
    <parent link="left_arm_hand_link"/>
    <child link="left_arm_right_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="70" velocity="0.05"/>
    <mimic joint="left_arm_finger_joint1" multiplier="1" offset="0"/>
  </joint>
  <link name="left_arm_right_finger">
    <collision>
      <origin xyz="0 -0.008 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>
  <joint name="left_arm_right_pad_mount" type="fixed">
    <parent link="left_arm_right_finger"/>
    <child link="left_arm_right_pad"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
  </joint>
  <link name="left_arm_right_pad">
    <collision>
      <geometry><box size="0.02 0.004 0.02"/></geometry>
    </collision>
  </link>

  <link name="right_arm_hand_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.06 0.2 0.05"/></geometry>
    </collision>
  </link>

  <joint name="right_arm_finger_joint1" type="prismatic">
    <parent link="right_arm_hand_link"/>
    <child link="right_arm_left_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="70" velocity="0.05"/>
  </joint>
  <link name="right_arm_left_finger">
    <collision>
      <origin xyz="0 0.008 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>
  <joint name="right_arm_left_pad_mount" type="fixed">
    <parent link="right_arm_left_finger"/>
    <child link="right_arm_left_pad"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
  </joint>
  <link name="right_arm_left_pad">
    <collision>
      <geometry><box size="0.02 0.004 0.02"/></geometry>
    </collision>
  </link>

  <joint name="right_arm_finger_joint2" type="prismatic">
    <parent link="right_arm_hand_link"/>
    <child link="right_arm_right_finger"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="70" velocity="0.05"/>
    <mimic joint="right_arm_finger_joint1" multiplier="1" offset="0"/>
  </joint>
  <link name="right_arm_right_finger">
    <collision>
      <origin xyz="0 -0.008 0.025" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.05"/></geometry>
    </collision>
  </link>
  <joint name="right_arm_right_pad_mount" type="fixed">
    <parent link="right_arm_right_finger"/>
    <child link="right_arm_right_pad"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
  </joint>
  <link name="right_arm_right_pad">
    <collision>
      <geometry><box size="0.02 0.004 0.02"/></geometry>
    </collision>
  </link>
<joint name="left_arm_mount" type="fixed"><parent link="torso"/><child link="left_arm_hand_link"/><origin xyz="-0.5 0 0"/></joint><joint name="right_arm_mount" type="fixed"><parent link="torso"/><child link="right_arm_hand_link"/><origin xyz="0.5 0 0"/></joint></robot>

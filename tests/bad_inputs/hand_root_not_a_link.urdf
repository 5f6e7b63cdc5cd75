<?xml version="1.0"?>
<!-- A three-fingered hand with two-link fingers, laid out like the common commercial
     three-fingered hands at about half their size: a round palm 56 mm across; fingers f1 and f2
     on one side turn about the palm normal by a spread angle (f2 mirrors f1 through <mimic>),
     f3 sits opposite; each finger has a proximal link (28 mm) and a distal link (22 mm) whose
     joint follows the proximal one at the same angle (<mimic multiplier="1">: the finger curls), and a
     rubber fingertip ball of radius 5 mm (it stands out of the links, 5 and 4 mm thick). Every joint angle 0 holds the fingers straight out
     along the palm normal (z); the flexion closes them toward the palm axis as it grows.
     Lengths in mm, angles in rad. The palm link's frame is at the middle of the palm face. -->
<robot name="two_link_hand">
  <link name="palm">
    <collision>
      <origin xyz="0 0 -4" rpy="0 0 0"/>
      <geometry><cylinder radius="28" length="8"/></geometry>
    </collision>
  </link>
  <joint name="f1_spread" type="revolute">
    <parent link="palm"/>
    <child link="f1_base"/>
    <origin xyz="12.0 20.784609690827 0" rpy="0 0 1.047197551197"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="1"/>
  </joint>
  <link name="f1_base"/>
  <joint name="f1_proximal" type="revolute">
    <parent link="f1_base"/>
    <child link="f1_proximal_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="5" velocity="1"/>
  </joint>
  <link name="f1_proximal_link">
    <collision>
      <origin xyz="0 0 14" rpy="0 0 0"/>
      <geometry><box size="5 8 24"/></geometry>
    </collision>
  </link>
  <joint name="f1_distal" type="revolute">
    <parent link="f1_proximal_link"/>
    <child link="f1_distal_link"/>
    <origin xyz="0 0 28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="5" velocity="1"/>
    <mimic joint="f1_proximal" multiplier="1" offset="0"/>
  </joint>
  <link name="f1_distal_link">
    <collision>
      <origin xyz="0 0 9" rpy="0 0 0"/>
      <geometry><box size="4 6 14"/></geometry>
    </collision>
  </link>
  <joint name="f1_tip_mount" type="fixed">
    <parent link="f1_distal_link"/>
    <child link="f1_tip"/>
    <origin xyz="0 0 22" rpy="0 0 0"/>
  </joint>
  <link name="f1_tip">
    <collision><geometry><sphere radius="5"/></geometry></collision>
  </link>
  <joint name="f2_spread" type="revolute">
    <parent link="palm"/>
    <child link="f2_base"/>
    <origin xyz="-12.0 20.784609690827 0" rpy="0 0 2.094395102393"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="5" velocity="1"/>
    <mimic joint="f1_spread" multiplier="-1" offset="0"/>
  </joint>
  <link name="f2_base"/>
  <joint name="f2_proximal" type="revolute">
    <parent link="f2_base"/>
    <child link="f2_proximal_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="5" velocity="1"/>
  </joint>
  <link name="f2_proximal_link">
    <collision>
      <origin xyz="0 0 14" rpy="0 0 0"/>
      <geometry><box size="5 8 24"/></geometry>
    </collision>
  </link>
  <joint name="f2_distal" type="revolute">
    <parent link="f2_proximal_link"/>
    <child link="f2_distal_link"/>
    <origin xyz="0 0 28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="5" velocity="1"/>
    <mimic joint="f2_proximal" multiplier="1" offset="0"/>
  </joint>
  <link name="f2_distal_link">
    <collision>
      <origin xyz="0 0 9" rpy="0 0 0"/>
      <geometry><box size="4 6 14"/></geometry>
    </collision>
  </link>
  <joint name="f2_tip_mount" type="fixed">
    <parent link="f2_distal_link"/>
    <child link="f2_tip"/>
    <origin xyz="0 0 22" rpy="0 0 0"/>
  </joint>
  <link name="f2_tip">
    <collision><geometry><sphere radius="5"/></geometry></collision>
  </link>
  <joint name="f3_proximal" type="revolute">
    <parent link="palm"/>
    <child link="f3_proximal_link"/>
    <origin xyz="-0.0 -24.0 0" rpy="0 0 4.712388980385"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="5" velocity="1"/>
  </joint>
  <link name="f3_proximal_link">
    <collision>
      <origin xyz="0 0 14" rpy="0 0 0"/>
      <geometry><box size="5 8 24"/></geometry>
    </collision>
  </link>
  <joint name="f3_distal" type="revolute">
    <parent link="f3_proximal_link"/>
    <child link="f3_distal_link"/>
    <origin xyz="0 0 28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.2" effort="5" velocity="1"/>
    <mimic joint="f3_proximal" multiplier="1" offset="0"/>
  </joint>
  <link name="f3_distal_link">
    <collision>
      <origin xyz="0 0 9" rpy="0 0 0"/>
      <geometry><box size="4 6 14"/></geometry>
    </collision>
  </link>
  <joint name="f3_tip_mount" type="fixed">
    <parent link="f3_distal_link"/>
    <child link="f3_tip"/>
    <origin xyz="0 0 22" rpy="0 0 0"/>
  </joint>
  <link name="f3_tip">
    <collision><geometry><sphere radius="5"/></geometry></collision>
  </link>
</robot>

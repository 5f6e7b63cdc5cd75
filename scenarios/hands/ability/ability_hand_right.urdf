<?xml version="1.0" encoding="UTF-8"?>
<!--
	NOTES:
	Units:
		Distance: m
		Angles: rad (only option)
		Mass: kg
		Inertia: kg*m^2
		
	Notes on intertia:
		-The inertias are calculated for uniform density using meshes with weights.
	
	Notes on finger q2:
		-The hand is a 4 bar linkage mechanism forming an 'X'. 4 bar linkages are not supported in the 
		urdf format. The motion of the second finger joint is fully defined by the motion of the first 
		finger joint. The calculation to find the index finger second joint angle given the first is provided
		in a matlab script elsewhere in this repository.
-->
<robot name="ability_hand">
   <link name="base">
      <visual name="wrist_mesh">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/wristmesh.STL" />
         </geometry>
      </visual>
      <inertial>
         <mass value="0.37511000" />
         <inertia ixx="3.76723021e-04" ixy="-2.33895460e-06" ixz="6.04325119e-06" iyy="4.67706269e-04" iyz="5.04572726e-05" izz="1.77650714e-04" />
         <origin xyz="6.54520000e-04 -5.98838000e-03 5.07726500e-02" rpy="0 0 0" />
      </inertial>
      <visual name="palm_mesh">
         <origin rpy="3.14148426 -0.08848813 -3.14036612" xyz="-24.0476665e-3 3.78124745e-3 32.32964923e-3" />
         <geometry>
            <mesh filename="models/FB_palm_ref_MIR.STL" />
         </geometry>
      </visual>
      <collision name="palm_mesh_coll">
         <origin rpy="3.14148426 -0.08848813 -3.14036612" xyz="-24.0476665e-3 3.78124745e-3 32.32964923e-3" />
         <geometry>
            <mesh filename="models/palm_hull_mir.STL" />
         </geometry>
      </collision>
   </link>
   <link name="index_L1">
      <inertial>
         <mass value="0.00636000" />
         <inertia ixx="2.85169621e-07" ixy="1.21454801e-08" ixz="2.02098452e-09" iyy="9.77683041e-07" iyz="-2.87547802e-10" izz="1.05411544e-06" />
         <origin xyz="1.77549969e-02 -2.13867669e-04 -2.02851433e-05" rpy="0 0 0" />
      </inertial>
      <visual name="index_mesh_1">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F1.STL" />
         </geometry>
      </visual>
      <collision name="index_mesh_coll_1">
         <origin rpy="0 0 0.0844739" xyz="0.0384727 0.0032577 0" />
         <geometry>
            <mesh filename="models/idx-F1-hull.STL" />
         </geometry>
      </collision>
   </link>
   <link name="index_L2">
      <inertial>
         <mass value="0.00600000" />
         <inertia ixx="4.06340451e-07" ixy="3.99862338e-07" ixz="-1.91966414e-09" iyy="9.13745257e-07" iyz="8.96846813e-10" izz="1.13382499e-06" />
         <origin xyz="1.52723400e-02 -1.00039197e-02 -3.11063902e-05" rpy="0 0 0" />
      </inertial>
      <visual name="index_mesh_2">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-Lg.STL" />
         </geometry>
      </visual>
      <collision name="index_mesh_coll_2">
         <origin rpy="0 0 0" xyz="0.0091241 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-Lg-hull.STL" />
         </geometry>
      </collision>
   </link>
   <joint name="index_q1" type="revolute">
      <parent link="base" />
      <child link="index_L1" />
      <origin xyz="-2.8e-2 -9e-3 9.6e-2" rpy=" 1.672 -1.317 -1.790 " />
      <axis xyz="0 0 1" />
      <limit lower="0.00" upper="1.74" effort="6.0" velocity="8.0677777442" />
      <dynamics damping="0.001" friction="0.001" />
   </joint>
   <joint name="index_q2" type="revolute">
      <parent link="index_L1" />
      <child link="index_L2" />
      <origin xyz="38.472723e-3 3.257695e-3 0.000000e-3" rpy="0 0 0.766" />
      <axis xyz="0 0 1" />
      <limit lower="0.00" upper="1.844" effort="6.0" velocity="8.0677777442" />
      <!-- angles in rad, efforts in N-m, velocity in rad/s -->
      <dynamics damping="0.001" friction="0.001" />
      <!-- Friction coefficient is not from quantitative measurement -->
      <mimic joint="index_q1" multiplier="1.05851325" />
   </joint>
   <link name="index_anchor" />
   <joint name="idx_anchor" type="fixed">
      <parent link="index_L2" />
      <child link="index_anchor" />
      <origin rpy="0 0 0" xyz="31.5541e-3  -10.44e-3 0.14e-3" />
   </joint>

   <link name="middle_L1">
      <inertial>
         <mass value="0.00636000" />
         <inertia ixx="2.85169621e-07" ixy="1.21454801e-08" ixz="2.02098452e-09" iyy="9.77683041e-07" iyz="-2.87547802e-10" izz="1.05411544e-06" />
         <origin xyz="1.77549969e-02 -2.13867669e-04 -2.02851433e-05" rpy="0 0 0" />
      </inertial>
      <visual name="middle_mesh_1">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F1.STL" />
         </geometry>
      </visual>
      <collision name="middle_mesh_coll_1">
         <origin rpy="0 0 0.0844739" xyz="0.0384727 0.0032577 0" />
         <geometry>
            <mesh filename="models/idx-F1-hull.STL" />
         </geometry>
      </collision>
   </link>
   <link name="middle_L2">
      <inertial>
         <mass value="0.00600000" />
         <inertia ixx="4.06340451e-07" ixy="3.99862338e-07" ixz="-1.91966414e-09" iyy="9.13745257e-07" iyz="8.96846813e-10" izz="1.13382499e-06" />
         <origin xyz="1.52723400e-02 -1.00039197e-02 -3.11063902e-05" rpy="0 0 0" />
      </inertial>
      <visual name="middle_mesh_2">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-Lg.STL" />
         </geometry>
      </visual>
      <collision name="middle_mesh_coll_2">
         <origin rpy="0 0 0" xyz="0.0091241 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-Lg-hull.STL" />
         </geometry>
      </collision>
   </link>
   <joint name="middle_q1" type="revolute">
      <parent link="base" />
      <child link="middle_L1" />
      <origin xyz=" -0.008 -0.012 0.099 " rpy=" 1.513 -1.322 -1.558 " />
      <limit lower="0.00" upper="1.74" effort="6.0" velocity="8.0677777442" />
      <dynamics damping="0.001" friction="0.001" />
      <axis xyz="0 0 1" />
   </joint>
   <joint name="middle_q2" type="revolute">
      <parent link="middle_L1" />
      <child link="middle_L2" />
      <origin xyz="38.472723e-3 3.257695e-3 0.000000" rpy="0 0 0.766" />
      <axis xyz="0 0 1" />
      <limit lower="0.00" upper="1.844" effort="6.0" velocity="8.0677777442" />
      <!-- angles in rad, efforts in N-m, velocity in rad/s -->
      <dynamics damping="0.001" friction="0.001" />
      <!-- Friction coefficient is not from quantitative measurement -->
      <mimic joint="middle_q1" multiplier="1.05851325" />
   </joint>
   <link name="middle_anchor" />
   <joint name="mid_anchor" type="fixed">
      <parent link="middle_L2" />
      <child link="middle_anchor" />
      <origin rpy="0 0 0" xyz="31.5541e-3  -10.44e-3 0.14e-3" />
   </joint>

   <link name="ring_L1">
      <inertial>
         <mass value="0.00636000" />
         <inertia ixx="2.85169621e-07" ixy="1.21454801e-08" ixz="2.02098452e-09" iyy="9.77683041e-07" iyz="-2.87547802e-10" izz="1.05411544e-06" />
         <origin xyz="1.77549969e-02 -2.13867669e-04 -2.02851433e-05" rpy="0 0 0" />
      </inertial>
      <visual name="ring_mesh_1">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F1.STL" />
         </geometry>
      </visual>
      <collision name="ring_mesh_coll_1">
         <origin rpy="0 0 0.0844739" xyz="0.0384727 0.0032577 0" />
         <geometry>
            <mesh filename="models/idx-F1-hull.STL" />
         </geometry>
      </collision>
   </link>
   <link name="ring_L2">
      <inertial>
         <mass value="0.00600000" />
         <inertia ixx="4.06340451e-07" ixy="3.99862338e-07" ixz="-1.91966414e-09" iyy="9.13745257e-07" iyz="8.96846813e-10" izz="1.13382499e-06" />
         <origin xyz="1.52723400e-02 -1.00039197e-02 -3.11063902e-05" rpy="0 0 0" />
      </inertial>
      <visual name="ring_mesh_2">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-Lg.STL" />
         </geometry>
      </visual>
      <collision name="ring_mesh_coll_2">
         <origin rpy="0 0 0" xyz="0.0091241 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-Lg-hull.STL" />
         </geometry>
      </collision>
   </link>
   <joint name="ring_q1" type="revolute">
      <parent link="base" />
      <child link="ring_L1" />
      <origin xyz=" 0.012 -0.010 0.097 " rpy=" 1.361 -1.315 -1.330 " />
      <limit lower="0.00" upper="1.74" effort="6.0" velocity="8.0677777442" />
      <dynamics damping="0.001" friction="0.001" />
      <axis xyz="0 0 1" />
   </joint>
   <joint name="ring_q2" type="revolute">
      <parent link="ring_L1" />
      <child link="ring_L2" />
      <origin xyz="38.472723e-3 3.257695e-3 0.000000" rpy="0 0 0.766" />
      <axis xyz="0 0 1" />
      <limit lower="0.00" upper="1.844" effort="6.0" velocity="8.0677777442" />
      <!-- angles in rad, efforts in N-m, velocity in rad/s -->
      <dynamics damping="0.001" friction="0.001" />
      <!-- Friction coefficient is not from quantitative measurement -->
      <mimic joint="ring_q1" multiplier="1.05851325" />
   </joint>
   <link name="ring_anchor" />
   <joint name="rng_anchor" type="fixed">
      <parent link="ring_L2" />
      <child link="ring_anchor" />
      <origin rpy="0 0 0" xyz="31.5541e-3  -10.44e-3 0.14e-3" />
   </joint>

   <link name="pinky_L1">
      <inertial>
         <mass value="0.00636000" />
         <inertia ixx="2.85169621e-07" ixy="1.21454801e-08" ixz="2.02098452e-09" iyy="9.77683041e-07" iyz="-2.87547802e-10" izz="1.05411544e-06" />
         <origin xyz="1.77549969e-02 -2.13867669e-04 -2.02851433e-05" rpy="0 0 0" />
      </inertial>
      <visual name="pinky_mesh_1">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F1.STL" />
         </geometry>
      </visual>
      <collision name="pinky_mesh_coll_1">
         <origin rpy="0 0 0.0844739" xyz="0.0384727 0.0032577 0" />
         <geometry>
            <mesh filename="models/idx-F1-hull.STL" />
         </geometry>
      </collision>
   </link>
   <link name="pinky_L2">
      <inertial>
         <mass value="0.00600000" />
         <inertia ixx="3.07970159e-07" ixy="2.80921010e-07" ixz="-2.72117073e-09" iyy="7.40775495e-07" iyz="1.08144438e-09" izz="8.93728844e-07" />
         <origin xyz="1.33249215e-02 -8.15894775e-03 -4.07689501e-05" rpy="0 0 0" />
      </inertial>
      <visual name="pinky_mesh_2">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/idx-F2.STL" />
         </geometry>
      </visual>
      <collision name="pinky_mesh_coll_2">
         <origin rpy="0 0 0" xyz="0.0091241 0 0" />
         <geometry>
            <mesh filename="models/idx-F2-hull.STL" />
         </geometry>
      </collision>
   </link>
   <joint name="pinky_q1" type="revolute">
      <parent link="base" />
      <child link="pinky_L1" />
      <origin xyz=" 0.031 -0.007 0.091 " rpy=" 1.410 -1.315 -1.313 " />
      <limit lower="0.00" upper="1.74" effort="6.0" velocity="8.0677777442" />
      <dynamics damping="0.001" friction="0.001" />
      <axis xyz="0 0 1" />
   </joint>
   <joint name="pinky_q2" type="revolute">
      <parent link="pinky_L1" />
      <child link="pinky_L2" />
      <origin xyz="38.472723e-3 3.257695e-3 0.000000" rpy="0 0 0.766" />
      <limit lower="0.00" upper="1.844" effort="6.0" velocity="8.0677777442" />
      <!-- angles in rad, efforts in N-m, velocity in rad/s -->
      <dynamics damping="0.001" friction="0.001" />
      <!-- Friction coefficient is not from quantitative measurement -->
      <axis xyz="0 0 1" />
      <mimic joint="pinky_q1" multiplier="1.05851325" />
   </joint>
   <link name="pinky_anchor" />
   <joint name="pnky_anchor" type="fixed">
      <parent link="pinky_L2" />
      <child link="pinky_anchor" />
      <origin rpy="0 0 0" xyz="31.5541e-3  -10.44e-3 0.14e-3" />
   </joint>

   <link name="thumb_L1">
      <inertial>
         <mass value="0.00200000" />
         <inertia ixx="1.19399127e-07" ixy="1.99799715e-08" ixz="-6.88490629e-08" iyy="2.50792788e-07" iyz="8.36717975e-09" izz="2.02280286e-07" />
         <origin xyz="1.42940200e-02 -1.88850000e-03 4.96979000e-03" rpy="0 0 0" />
      </inertial>
      <visual name="thumb_mesh_1">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/thumb-F1-MIR.STL" />
         </geometry>
      </visual>
      <collision name="thumb_coll_mesh_1">
         <origin rpy="1.832596 0 0" xyz="0.0278284 0 0.0147507" />
         <geometry>
            <mesh filename="models/thumb-F1-MIR-hull.STL" />
         </geometry>
      </collision>
   </link>
   <link name="thumb_L2">
      <inertial>
         <mass value="0.06000000" />
         <inertia ixx="8.10858569e-06" ixy="-7.50865328e-06" ixz="-6.23786727e-08" iyy="2.16060955e-05" iyz="-1.00037755e-07" izz="2.58546348e-05" />
         <origin xyz="2.77624500e-02 5.62171000e-03 3.76111000e-03" rpy="0 0 0" />
      </inertial>
      <visual name="thumb_mesh_2">
         <origin rpy="0 0 0" xyz="0 0 0" />
         <geometry>
            <mesh filename="models/thumb-F2-right.STL" />
         </geometry>
      </visual>
      <collision name="thumb_hull_mesh_2">
         <origin rpy="-3.141592 0 0.3438291" xyz="0.0651867 0.0233402 0.00393483" />
         <geometry>
            <mesh filename="models/thumb-F2-hull.STL" />
         </geometry>
      </collision>
   </link>
   <joint name="thumb_q1" type="revolute">
      <parent link="base" />
      <child link="thumb_L1" />
      <origin xyz="-24.0476665e-3 3.78124745e-3 32.32964923e-3" rpy="-0.01675973 -0.08689062 -2.95079797" />
      <axis xyz="0 0 1" />
      <limit lower="-1.74" upper="0" effort="1.2" velocity="40.338888721" />
      <!-- angles in rad, efforts in N-m, velocity in rad/s -->
      <dynamics damping="0.001" friction="0.001" />
      <!-- Friction coefficient is not from quantitative measurement -->
   </joint>
   <joint name="thumb_q2" type="revolute">
      <parent link="thumb_L1" />
      <child link="thumb_L2" />
      <origin xyz=" 27.8283501e-3 1.7436510745838653e-19 14.7507e-3 " rpy=" 1.832595714594045 -0.0 5.366520605522463e-18 " />
      <axis xyz="0 0 1" />
      <limit lower="0.00" upper="1.74" effort="6.0" velocity="8.0677777442" />
      <!-- angles in rad, efforts in N-m, velocity in rad/s -->
      <dynamics damping="0.001" friction="0.001" />
      <!-- Friction coefficient is not from quantitative measurement -->
   </joint>
   <link name="thumb_anchor" />
   <joint name="thmb_anchor" type="fixed">
      <parent link="thumb_L2" />
      <child link="thumb_anchor" />
      <origin rpy="0 0 0" xyz="52.00122724e-3 28.00869333e-3 6.98483578e-3" />
   </joint>

</robot>

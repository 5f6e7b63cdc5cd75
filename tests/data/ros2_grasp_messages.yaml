# The ROS 2 messages a moveit_msgs/msg/Grasp is made of: each message's fields, in order, and
# their types (a message name, a primitive, or a list of either with []). Listed here from the
# messages' published definitions (moveit_msgs 2.x; common_interfaces: geometry_msgs, std_msgs,
# trajectory_msgs; rcl_interfaces: builtin_interfaces), which are BSD-3-Clause and Apache-2.0
# licensed; only the field names and types are taken, no comment or text of theirs.
moveit_msgs/Grasp:
  id: string
  pre_grasp_posture: trajectory_msgs/JointTrajectory
  grasp_posture: trajectory_msgs/JointTrajectory
  grasp_pose: geometry_msgs/PoseStamped
  grasp_quality: float64
  pre_grasp_approach: moveit_msgs/GripperTranslation
  post_grasp_retreat: moveit_msgs/GripperTranslation
  post_place_retreat: moveit_msgs/GripperTranslation
  max_contact_force: float32
  allowed_touch_objects: string[]
moveit_msgs/GripperTranslation:
  direction: geometry_msgs/Vector3Stamped
  desired_distance: float32
  min_distance: float32
trajectory_msgs/JointTrajectory:
  header: std_msgs/Header
  joint_names: string[]
  points: trajectory_msgs/JointTrajectoryPoint[]
trajectory_msgs/JointTrajectoryPoint:
  positions: float64[]
  velocities: float64[]
  accelerations: float64[]
  effort: float64[]
  time_from_start: builtin_interfaces/Duration
geometry_msgs/PoseStamped:
  header: std_msgs/Header
  pose: geometry_msgs/Pose
geometry_msgs/Pose:
  position: geometry_msgs/Point
  orientation: geometry_msgs/Quaternion
geometry_msgs/Point:
  x: float64
  y: float64
  z: float64
geometry_msgs/Quaternion:
  x: float64
  y: float64
  z: float64
  w: float64
geometry_msgs/Vector3Stamped:
  header: std_msgs/Header
  vector: geometry_msgs/Vector3
geometry_msgs/Vector3:
  x: float64
  y: float64
  z: float64
std_msgs/Header:
  stamp: builtin_interfaces/Time
  frame_id: string
builtin_interfaces/Time:
  sec: int32
  nanosec: uint32
builtin_interfaces/Duration:
  sec: int32
  nanosec: uint32

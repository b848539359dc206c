# The ROS 2 interface of an Interbotix LoCoBot PX100, relative to the robot's namespace.
#
# Matches the Interbotix ROS 2 stack interbotix_ros_rovers (branch humble, xslocobot_control
# with `use_base:=true`) and the realsense2_camera 4.x driver, as listed in
# ../shared/reference/locobot_px100.md ("ROS 2 interface of the LoCoBot"). Topic names differ
# between releases: change them here (or point --topic-map at a copy), never in code.
#
# key: what pgswarm means by the topic (code refers to keys only)
#   name: topic name relative to the robot namespace (no leading slash)
#   type: ROS 2 message type, package/msg/Name
#   role: sensor (robot -> pgswarm) or command (pgswarm -> robot)
release: interbotix_ros_rovers humble, realsense2_camera 4.x
namespace: locobot
base: create3
topics:
  joint_group_command:
    name: commands/joint_group
    type: interbotix_xs_msgs/msg/JointGroupCommand
    role: command
  joint_single_command:
    name: commands/joint_single
    type: interbotix_xs_msgs/msg/JointSingleCommand
    role: command
  joint_states:
    name: joint_states
    type: sensor_msgs/msg/JointState
    role: sensor
  base_twist:
    name: mobile_base/cmd_vel
    type: geometry_msgs/msg/Twist
    role: command
  odometry:
    name: mobile_base/odom
    type: nav_msgs/msg/Odometry
    role: sensor
  imu:
    name: mobile_base/imu
    type: sensor_msgs/msg/Imu
    role: sensor
  color_image:
    name: camera/color/image_raw
    type: sensor_msgs/msg/Image
    role: sensor
  color_compressed:
    name: camera/color/image_raw/compressed
    type: sensor_msgs/msg/CompressedImage
    role: sensor
  color_info:
    name: camera/color/camera_info
    type: sensor_msgs/msg/CameraInfo
    role: sensor
  depth_image:
    name: camera/aligned_depth_to_color/image_raw
    type: sensor_msgs/msg/Image
    role: sensor
  depth_info:
    name: camera/aligned_depth_to_color/camera_info
    type: sensor_msgs/msg/CameraInfo
    role: sensor
# Other bases and releases: only the topics that differ. Kobuki bases published the base topics
# under the ROS 1 names (reference: "confirm on the robot"); newer realsense drivers nest the
# camera one level deeper.
variants:
  kobuki:
    base_twist: mobile_base/commands/velocity
    imu: mobile_base/sensors/imu_data
  realsense_nested:
    color_image: camera/camera/color/image_raw
    color_compressed: camera/camera/color/image_raw/compressed
    color_info: camera/camera/color/camera_info
    depth_image: camera/camera/aligned_depth_to_color/image_raw
    depth_info: camera/camera/aligned_depth_to_color/camera_info

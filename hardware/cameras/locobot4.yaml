# Colour camera of locobot4 (Intel RealSense D435, colour stream at 640x480), in the ROS
# camera_calibration format. These are the datasheet-level values of
# ../shared/reference/locobot_px100.md (fx ~ fy ~ 606-617, cx ~ 320, cy ~ 240: an estimate,
# every unit differs): replace them with this robot's own calibration
# (ros2 run camera_calibration cameracalibrator, or the driver's factory intrinsics from
# /locobot4/camera/color/camera_info). The agent prefers the live camera_info when the driver
# publishes it and scales these to the image size it receives.
image_width: 640
image_height: 480
camera_name: locobot4_color
camera_matrix:
  rows: 3
  cols: 3
  data: [612.0, 0.0, 320.0, 0.0, 612.0, 240.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]

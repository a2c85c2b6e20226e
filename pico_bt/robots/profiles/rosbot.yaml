# ROSbot as the course framework emc_system configures it.
description: ROSbot (differential base, 360-degree lidar) through emc_system on ROS 1.
ros: 1
topics:
  laser: {topic: /transformed_scan, type: sensor_msgs/LaserScan}
  odometry: {topic: /odom, type: nav_msgs/Odometry}
  base_reference: {topic: /cmd_vel, type: geometry_msgs/Twist}
  speech: {topic: /text_to_speech/input, type: std_msgs/String}
  bumpers:
    - {topic: /base_f_bumper_sensor, type: std_msgs/Bool}
    - {topic: /base_b_bumper_sensor, type: std_msgs/Bool}
  door: {topic: /open_door, type: std_msgs/Empty}
frames: {base: base_link, odometry: odom}
laser:
  # loose bounds (the exact geometry of /transformed_scan was not at hand): a 360-degree
  # lidar, possibly cropped to the front
  beams: {min: 180, max: 3300}
  fov_rad: {min: 1.5, max: 6.3}
  range_max_m: {min: 4.0, max: 41.0}
clock: auto

# HERO (TU/e's Toyota HSR) as the course framework emc_system configures it.
description: HERO (Toyota HSR base) through emc_system on ROS 1.
ros: 1
topics:
  laser: {topic: /hero/base_scan, type: sensor_msgs/LaserScan}
  odometry: {topic: /hero/base/measurements, type: nav_msgs/Odometry}
  base_reference: {topic: /hero/base/references, type: geometry_msgs/Twist}
  speech: {topic: /hero/text_to_speech/input, type: std_msgs/String}
  bumpers:
    - {topic: /hero/base_f_bumper_sensor, type: std_msgs/Bool}
    - {topic: /hero/base_b_bumper_sensor, type: std_msgs/Bool}
  door: {topic: /hero/open_door, type: std_msgs/Empty}
frames: {base: base_link, odometry: odom}
laser:
  # loose bounds: HERO's exact scan geometry was not at hand when this file was written;
  # they still catch a wrong topic (a 3-D cloud, a depth image, a 360-degree lidar)
  beams: {min: 180, max: 2200}
  fov_rad: {min: 1.5, max: 4.8}
  range_max_m: {min: 4.0, max: 61.0}
clock: auto

# PICO, the TU/e Embedded Motion Control robot (2018-2019), through the course framework.
description: PICO (holonomic base, Hokuyo laser) through emc_system on ROS 1.
ros: 1
topics:
  laser: {topic: /pico/laser, type: sensor_msgs/LaserScan}
  # odometry and base reference: "under /pico/" (emc_system); the names below are the ones
  # TU/e's fast_simulator gave PICO: check them against your robot (rostopic list)
  odometry: {topic: /pico/odom, type: nav_msgs/Odometry}
  base_reference: {topic: /pico/cmd_vel, type: geometry_msgs/Twist}
  speech: {topic: /pico/text_to_speech/input, type: std_msgs/String}  # as HERO's, under /pico/
frames: {base: base_link, odometry: odom}
laser:
  # the real Hokuyo: 1081 beams over +-2.356 rad to 60 m; the EMC simulator: 1000 beams
  # over +-2 rad to 10 m. Both are PICO.
  beams: {min: 1000, max: 1081}
  fov_rad: {min: 3.9, max: 4.8}
  range_max_m: {min: 9.0, max: 61.0}
clock: auto

"""Robots: the ``RobotIO`` contract over rosbridge, for the course's ROS robots.

A robot profile (``profiles``: a YAML data file per robot, validated like maps) names the
robot's topics, message types, frames and what its laser should look like; the bridge IO
(``bridge``) talks the rosbridge v2 protocol through ``roslibpy`` to a ``rosbridge_server``
on the robot (ROS 1 or ROS 2; no ROS on the laptop) and follows the robot's clock
(``clocks``). It sits at the runtime level: it implements the IO contract and may import
only ``pico_bt.core``; the CLI picks it with ``pico-bt run TREE --robot NAME --bridge URL``.
"""

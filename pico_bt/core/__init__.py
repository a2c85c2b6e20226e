"""The ground floor: what every other package may use, and which imports nothing above it.

The IO contract (``io``: ``RobotIO``, the EMC message types, the robot's limits), the
blackboard keys and failure reasons (``keys``), planar transforms (``geometry``), scan points
and the closest point (``scan``), what a simulator knows for scoring (``truth``), input
problems with file, line and place (``problems``), YAML with line numbers (``yaml_source``),
atomic file writes (``files``) and where the bundled trees and maps are (``bundled``).
May import: numpy, pydantic, PyYAML and the standard library; nothing of ``pico_bt``
outside ``core``.
"""

"""Mapping: the semantic world model and everything that reads or corrects it.

Rooms, doors and corners in global coordinates with the door tree (``world_model``), room
geometry and scan points (``rooms``), point-to-line ICP localisation against the mapped walls
(``localisation``) and the walls it matches against, merged from fitted lines
(``wall_merge``), versioned JSON files written atomically (``persistence``) and the object
search, which reads the model's walls (``object_search``), and line of sight on the
occupancy grid for where to look from (``views``). Pure functions and plain data.
May import ``pico_bt.core``.
"""

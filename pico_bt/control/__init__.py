"""Control: how PICO moves: drive control, the final velocity filter, planning and paths.

Holonomic P control toward a setpoint with a braking curve (``drive``), the last filter on
every command (limits, nothing toward a close obstacle, ``velocity_filter``), routes through
doors and the door stack (``planning``) and shortest collision-free paths on a grid
(``paths``). Pure functions. May import ``pico_bt.core``, ``pico_bt.mapping`` (routes run on
the world model) and ``pico_bt.worlds``.
"""

"""Perception: pure numpy functions of one laser scan, and of ten of them.

Wall lines by split-and-merge (``lines``), exits (doors, corridor mouths) where points leave
a wall line and come back farther (``exits``), the furthest point (``furthest``); corners and
doors with their
evidence, searched both ways (``features``); features averaged over stationary scans
(``averaging``); the last scans' points as one rolling window (``point_window``). Arrays and a frozen parameters object in, a small frozen dataclass out: no
IO, no blackboard, no globals. May import ``pico_bt.core``.
"""

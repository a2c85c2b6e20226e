"""Runtime: the loop that ticks a tree against a robot IO.

The IO layer writes one sensor snapshot to the blackboard before each tick and sends one
filtered command after it (``sensing``); the runner ticks at the tree's rate on the IO's
clock until the root ends, the IO stops or time runs out, and tells its observers about each
tick (``runner``). It knows no mission and no file format.
May import ``pico_bt.core``, ``pico_bt.perception`` (where something moved in,
``moving_view.MovedInMemory``), ``pico_bt.control`` (the velocity filter) and ``pico_bt.trees``
(the blackboard access of ``trees.board``; trees sit below runtime in the house).
"""

"""Session: one whole ``pico-bt run``, from input files to what a run writes.

Load and check every input before anything runs (tree, map, mission, the mission's files),
build the IO the caller chooses, run, score through the mission plug-in and write
``summary.json``, the picture, the run log and the mission's files (``run``), with a progress
display (``progress``). May import every engine package below it (``core`` to ``review``);
only the CLI (and the sweeps) import it.
"""

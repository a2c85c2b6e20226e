"""Review: looking at a run afterwards: the run log, input replay, the stepper, the viewer.

The per-tick run log (``runlog``: format, recorder and writer, reader), replaying the logged
inputs through the tree to find the first tick that decides differently (``replay``), a
terminal stepper (``stepper``) and the single-file HTML viewer (``html_viewer`` with the
page's assets in ``viewer/``). May import ``pico_bt.core``, ``pico_bt.worlds``,
``pico_bt.trees``, ``pico_bt.runtime`` and ``pico_bt.missions`` (replay gives the tree the
run's files again through its mission).
"""

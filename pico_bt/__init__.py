"""pico-bt: a behaviour-tree mission executive for PICO (TU/e Embedded Motion Control).

The engine, in subpackages by concept whose imports only point down the house
(``README.md``, "The house"): ``core`` at the ground; ``perception``, ``mapping``,
``worlds``; ``control``, ``trees``; ``missions`` and ``runtime``; ``review``; ``session``; the
``cli`` on top. ``pico_bt.behaviours`` (the folder ``behaviours/``: py-trees leaves and
decorators) and ``pico_bt.sim`` (the folder ``sim/``: the simulator, one IO among others)
install into the same namespace; bundled trees and maps install as ``pico_bt.data``.
"""

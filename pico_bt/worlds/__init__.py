"""Worlds: map files and what is drawn or generated from them.

The map formats of ``specs/map-format.md`` behind one ``WorldMap`` (``maps``), run and map
pictures (``pictures``), writing generated maps checked and atomically (``generation``) and
the geometry checks that mission generators share (``layout_checks``). The generators
themselves belong to their missions (``pico_bt.missions.<name>.generator``).
May import ``pico_bt.core``.
"""

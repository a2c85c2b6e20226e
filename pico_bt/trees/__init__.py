"""Trees: YAML behaviour-tree files, validated as a whole and built into py_trees.

The registry of node types with their parameter models and "did you mean" (``registry``),
the loader with includes, the safety layer and every problem at once (``loader``) and the
Graphviz rendering, optionally coloured by one tick of a run (``render``), and the
blackboard reads and writes in one step that the IO layer and the leaves use (``board``).
The behaviours register into the registry from above; this package names none of them.
May import ``pico_bt.core`` and ``pico_bt.worlds`` (a tree names its default map).
"""

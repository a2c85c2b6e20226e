"""Sweeps: many runs of one tree over maps, seeds, profiles and faults, and what they show.

``pico-bt sweep`` expands a sweep (``spec``: maps as files, globs or generated families,
seeds, profiles, fault sets) into jobs, runs them in long-lived worker processes through
the session layer (``worker``; local processes or a Dask cluster, ``executors``), keeps one
table of every run with the tree's hashes and the code version, resumable and safe to
interrupt (``table``, ``engine``), and reads tables back for a report (``report``: one
offline HTML file with success rates and their Wilson intervals, failures with pictures and
the command that reproduces each, and SVG plots) and an A/B comparison of two sweeps
(``compare``: McNemar and Wilcoxon on paired runs, ``stats``). It may import every engine
package up to ``session``; the behaviours, the missions and the IO come from the caller (the
CLI) as importable functions, so workers on other machines build the same ones.
"""

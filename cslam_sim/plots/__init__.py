"""Every figure the package draws, in one home (matplotlib, Agg canvas; functions that
draw take an ``Axes``, functions that save wrap them):

- ``run``: a run folder's figures (trajectories, maps, error maps, consistency);
- ``sweep``: a sweep report's figures (metric against a grid axis, per variant);
- ``codecs``: the compression benchmark's Fig. 10-style figures.
"""

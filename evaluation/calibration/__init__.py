"""Calibrating the planner's edge statistics on our own simulator: the traversal campaign over
(edge, configuration) cells, its seeds and progress file, the map it writes, and the comparison
with a reference map's measured statistics (CMU's, on CP3)."""

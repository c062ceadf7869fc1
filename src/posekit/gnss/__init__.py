"""GNSS: GPS positioning from satellites and pseudoranges (the layer above geodesy).

``solve_position`` (moved here from ``posekit.geodesy``; the old names keep working) solves
receiver position and clock from satellite ECEF positions and corrected pseudoranges.
"""

from posekit.gnss.solve import DOP, PositionFix, solve_position

__all__ = ["DOP", "PositionFix", "solve_position"]

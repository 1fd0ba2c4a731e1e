"""Results: solutions with their status, result records, pictures, figures, VTK and video output.

``ancf_casadi.results`` also offers the centreline post-processing functions (``point``, ``rotation``,
``node_positions``, ...) of :mod:`ancf_casadi.model.points` and the records of
:mod:`ancf_casadi.results.records`.
"""

from ancf_casadi.model.points import material_point, node_positions, pad3, point, rotation, stations
from ancf_casadi.results.records import displacement_table, point_record, summary

__all__ = [
    "displacement_table",
    "material_point",
    "node_positions",
    "pad3",
    "point",
    "point_record",
    "rotation",
    "stations",
    "summary",
]

"""Results: what a solve gives back and how it is reported.

This layer owns the solutions with their status (:mod:`~ancf_casadi.results.solution`), the point, displacement
and summary records (:mod:`~ancf_casadi.results.records`), and the outputs of a run: the sampled centreline
(:mod:`~ancf_casadi.results.centreline`), the shape tables and the command line's pictures
(:mod:`~ancf_casadi.results.pictures`), figures and animations (:mod:`~ancf_casadi.results.figures`, matplotlib
imported lazily), MP4 video and VTK time series.  It reads models and states and imports no solver: the solvers
build its solutions, and the selection, the control and the command line read them.  ``ancf_casadi.results`` also
offers the centreline post-processing functions (``point``, ``rotation``, ``node_positions``, ...) of
:mod:`ancf_casadi.model.points` and the records.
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

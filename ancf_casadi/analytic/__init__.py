"""Independent reference solutions (no ANCF): linear beam theory, the elastica, the circular arc
(:mod:`.elastica`), and exact planar and spatial rods by shooting (:mod:`.rod`)."""

from .elastica import (
    ElasticaTip,
    cantilever_elastica,
    circular_arc_tip,
    euler_bernoulli_force,
    euler_bernoulli_moment,
)
from .rod import Rod, RodMeasure, RodSolution, reference_centreline, solve_rod

__all__ = [
    "ElasticaTip",
    "Rod",
    "RodMeasure",
    "RodSolution",
    "cantilever_elastica",
    "circular_arc_tip",
    "euler_bernoulli_force",
    "euler_bernoulli_moment",
    "reference_centreline",
    "solve_rod",
]

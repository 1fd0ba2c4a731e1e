"""Independent reference solutions (no ANCF): linear beam theory, the elastica, the circular arc
(:mod:`.elastica`), exact planar and spatial rods by shooting (:mod:`.rod`), planar chains of rods (frames, arches:
:mod:`.chain`) with their equilibrium paths (:mod:`.arclength`), and three structure benchmarks
(:mod:`.structures`)."""

from ancf_casadi.analytic.arclength import PathOptions, SmallPath, trace
from ancf_casadi.analytic.chain import ChainGraphs, Junction, PlanarChain, Support, chain_graphs
from ancf_casadi.analytic.elastica import (
    ElasticaTip,
    cantilever_elastica,
    circular_arc_tip,
    euler_bernoulli_force,
    euler_bernoulli_moment,
)
from ancf_casadi.analytic.rod import Rod, RodMeasure, RodSolution, reference_centreline, solve_rod
from ancf_casadi.analytic.structures import (
    StructurePath,
    arch_chain,
    arch_path,
    bend45_rod,
    bend45_tip,
    lee_frame_chain,
    lee_frame_path,
)

__all__ = [
    "ChainGraphs",
    "ElasticaTip",
    "Junction",
    "PathOptions",
    "PlanarChain",
    "Rod",
    "RodMeasure",
    "RodSolution",
    "SmallPath",
    "StructurePath",
    "Support",
    "arch_chain",
    "arch_path",
    "bend45_rod",
    "bend45_tip",
    "cantilever_elastica",
    "chain_graphs",
    "circular_arc_tip",
    "euler_bernoulli_force",
    "euler_bernoulli_moment",
    "lee_frame_chain",
    "lee_frame_path",
    "reference_centreline",
    "solve_rod",
    "trace",
]

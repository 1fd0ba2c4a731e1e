"""Post-processing cost on long meshes: ``StaticSolution.tip()`` and the node table.

    python benchmarks/bench_results.py [--elements 10000]

Times the tip record (position, displacement, unwrapped rotation) and the centreline positions of every
node for a cantilever of ``ne`` elements at a random configuration (no solve: the cost is the
post-processing alone).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import ancf_casadi as ac
from ancf_casadi.model.points import node_positions
from ancf_casadi.results.solution import StaticSolution
from ancf_casadi.status import Status


def run(n_elements: int) -> dict:
    beam = ac.Beam("ne", 1.0, 0.01, 0.01, n_elements)
    model = ac.Model(beam, ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0, "paper")], [ac.PointForce(1.0, (0.0, -1.0))])
    x = 1e-4 * np.random.default_rng(0).normal(size=model.n_free)
    sol = StaticSolution(model, x, 1.0, Status.CONVERGED, 0, 0.0, 0.0)
    t0 = time.perf_counter()
    sol.tip()
    tip_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    node_positions(model.dofs, sol.q)
    nodes_s = time.perf_counter() - t0
    return {"n_elements": n_elements, "tip_s": tip_s, "nodes_s": nodes_s}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--elements", type=int, default=10_000)
    print(json.dumps(run(parser.parse_args().elements)))


if __name__ == "__main__":
    main()

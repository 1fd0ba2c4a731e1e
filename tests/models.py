"""Models the library tests build: the paper's cantilever cases (Tables 2, 3 and 5), defined here so that
the library's tests do not depend on the studies (which have their own tests)."""

from __future__ import annotations

from dataclasses import dataclass

import ancf_casadi as ac


@dataclass(frozen=True)
class Case:
    name: str
    height: float
    width: float
    force: float = 0.0  # tip force along -Y (N)
    moment: float = 0.0  # tip moment M_z (N m)
    length: float = 1.0
    E: float = 2e11
    nu: float = 0.3


# the paper's load cases: Table 2 (slender, tip force), Table 3 (slender, tip moment), Table 5 (thick)
CASES = {
    "slender_force": Case("slender_force", 0.01, 0.01, force=10.0),
    "slender_moment": Case("slender_moment", 0.01, 0.01, moment=-10.0),
    "thick_force": Case("thick_force", 0.5, 0.1, force=1e8),
}


def build_model(
    case: Case, element: str, n_elements: int, clamp: ac.ClampPreset = ac.ClampPreset.PAPER, symmetry: bool = True
) -> ac.Model:
    """The cantilever of ``case``: the paper's clamp at X = 0 (and, in 3D, the mirror symmetry about
    Z = 0), the tip load, the paper's shear factor."""
    el = ac.get_element(element)
    law = ac.Law.ISOTROPIC if el.dim == 3 else ac.Law.PLANE_STRESS
    material = ac.Material(law, case.E, case.nu, shear_factor=ac.paper_shear_factor(case.nu))
    beam = ac.Beam(el, case.length, case.height, case.width, n_elements)
    constraints: list = [ac.Clamp(0.0, clamp)] + ([ac.Symmetry()] if el.dim == 3 and symmetry else [])
    loads: list = []
    if case.force:
        loads.append(ac.PointForce(case.length, (0.0, -case.force, 0.0)[: el.dim]))
    if case.moment:
        loads.append(ac.PointMoment(case.length, case.moment if el.dim == 2 else (0.0, 0.0, case.moment)))
    return ac.Model(beam, material, constraints, loads, threads=2 if el.dim == 3 else 1)

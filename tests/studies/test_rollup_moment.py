"""The roll-up's tip moment on a continuum element: on the tip section, not on the centreline tangent r_X.

On r_X the moment is a couple at a point: the last element shears into a kink that sharpens with the mesh
(NE at k = 1: largest Green strain 0.046, 0.092, 0.190 with 80, 160, 320 elements), and NE with 640
elements stops at k = 0.7378 where the kink reaches St. Venant-Kirchhoff's compressive limit.
"""

import math

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi_studies import rollup


def _rolled(n: int, moment: str | None = None) -> ac.StaticSolution:
    return ac.solve_static(rollup.model("ne", n, moment), ac.Newton(), steps=10)


def _tip_shear_deg(sol) -> float:
    """The angle (degrees) by which the tip's r_X leaves the normal of the tip section r_Y (NE: per node
    r, r_X, r_Y-, r_Y+)."""
    q = np.asarray(sol.q).ravel()
    rx, ry = q[-6:-4], (q[-4:-2] + q[-2:]) / 2
    return abs(90.0 - math.degrees(math.acos(rx @ ry / (np.linalg.norm(rx) * np.linalg.norm(ry)))))


def test_the_rollup_moment_turns_the_section_and_leaves_no_kink_at_the_tip():
    """Before (moment on r_X): NE 80 at k = 1 sheared the tip by 6.3 degrees (3.1 with 40 elements), its largest
    strain 0.046 against 0.0296 with 40 elements; on the section the tip stays square (3e-3 degrees) and the
    strain 0.0288 is that of the coarser mesh (0.0289), the bending strain (h / 2) 2 pi / L = 0.031 within
    the 8 % of the Green measure and the shift of the neutral axis."""
    coarse, fine = _rolled(40), _rolled(80)
    assert fine.lam == 1.0
    assert _tip_shear_deg(fine) < 0.1
    assert fine.max_strain == pytest.approx(coarse.max_strain, rel=0.03)
    assert fine.max_strain == pytest.approx(0.005 * 2 * math.pi, rel=0.1)


def test_a_cable_in_the_rollup_takes_the_moment_on_r_x():
    assert rollup.model("cable5", 4).loads[0].formulation is ac.MomentFormulation.ROTATION
    assert rollup.model("ne_ans", 4).loads[0].formulation is ac.MomentFormulation.SECTION


def test_the_selection_puts_a_section_moment_on_r_x_for_a_cable():
    from ancf_casadi.selection.remesh import with_element

    template = rollup.model("ne", 4)
    assert with_element(template, "cable5", 4).loads[0].formulation is ac.MomentFormulation.ROTATION
    assert with_element(template, "ne_ans", 8).loads[0].formulation is ac.MomentFormulation.SECTION

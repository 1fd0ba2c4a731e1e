"""Materials: plane strain against plane stress on a slender beam."""

import pytest

import ancf_casadi as ac


@pytest.mark.parametrize("element", ["ne", "patsh"])
def test_plane_strain_bends_with_the_plane_strain_modulus(element):
    """A slender cantilever (h/L = 0.01) bends as Euler–Bernoulli with the modulus E under plane stress and
    E / (1 - nu^2) under plane strain, so the tip deflections stand in the ratio 1 - nu^2 = 0.91; shear and
    the section's Poisson effects enter at order (h/L)^2 = 1e-4 (the elements whose section deforms
    through the height)."""
    tips = []
    for law in (ac.plane_stress, ac.plane_strain):
        model = ac.Model(
            ac.Beam(element, 1.0, 0.01, 0.01, 10),
            law(2e11, 0.3, shear_factor=ac.paper_shear_factor(0.3)),
            [ac.Clamp(0.0, "paper")],
            [ac.PointForce(1.0, (0.0, -1.0))],
        )
        tips.append(ac.solve_static(model, ac.Newton()).tip()["displacement"][1])
    assert tips[1] / tips[0] == pytest.approx(1 - 0.3**2, abs=1e-3)
    assert ac.plane_strain(2e11, 0.3).law is ac.Law.PLANE_STRAIN

"""The spatial cable ``cable3d``: the planar cable in its plane, and the exact spatial rod out of it."""

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi import analytic as an

# a stocky square section (I_y = I_z, where the isotropic bending of the cable is exact), axial strain ~1e-3
L, H, W, E = 1.0, 0.1, 0.1, 1.0e6
EA, EI = E * H * W, E * W * H**3 / 12
CLAMP = ac.Clamp(0.0, free=("r_X.x",))  # position and direction fixed, the stretch free, as the rod's clamp


def tip(element: str, n: int, measure: str, force, moment=None) -> np.ndarray:
    el = ac.get_element(element)
    loads = [ac.PointForce(L, force)]
    if moment is not None:
        loads.append(ac.PointMoment(L, moment))
    model = ac.Model(
        ac.Beam(el, L, H, W, n),
        ac.Material("isotropic" if el.dim == 3 else "plane_stress", E, 0.0, measure=measure),
        [CLAMP],
        loads,
    )
    return np.array(ac.solve_static(model, ac.Newton()).tip()["displacement"])


def test_cable3d_has_twelve_coordinates_per_element():
    el = ac.get_element("cable3d")
    assert el.n_dofs == 12 and el.dim == 3 and el.coordinates == ("r", "r_X")


@pytest.mark.parametrize("measure", ["green", "reissner"])
def test_in_plane_load_reproduces_the_planar_cable(measure):
    """Same interpolation, same energy restricted to the X–Y plane: identical to Newton's tolerance."""
    planar = tip("cable", 4, measure, (0.5 * EI, -2.0 * EI), 1.0 * EI)
    spatial = tip("cable3d", 4, measure, (0.5 * EI, -2.0 * EI, 0.0), (0.0, 0.0, 1.0 * EI))
    np.testing.assert_allclose(spatial[:2], planar, rtol=0, atol=1e-12)
    assert spatial[2] == 0.0


def test_out_of_plane_load_is_the_planar_load_turned():
    """A tip force along -Z bends the square-section cable in the X–Z plane as the planar one in X–Y."""
    planar = tip("cable", 4, "reissner", (0.0, -2.0 * EI))
    spatial = tip("cable3d", 4, "reissner", (0.0, 0.0, -2.0 * EI))
    np.testing.assert_allclose(spatial, [planar[0], 0.0, planar[1]], rtol=0, atol=1e-12)


FORCE = (0.5 * EI, -1.5 * EI, -1.5 * EI)  # axial, and out of the X–Y plane


def _errors(meshes, measure):
    ref = an.solve_rod(an.Rod(L, EA=EA, EI_z=EI, measure=measure), force=FORCE, steps=2000).tip_displacement
    return [np.linalg.norm(tip("cable3d", n, measure, FORCE) - ref) / np.linalg.norm(ref) for n in meshes]


@pytest.mark.parametrize("measure", ["reissner", "green"])
def test_spatial_cantilever_converges_to_the_exact_rod(measure):
    """Oblique tip force: fourth order at least (measured ratios about 44 and 39 per halving), 4 -> 16
    elements, against the spatial shooting solution of the same measure."""
    e4, e8, e16 = _errors((4, 8, 16), measure)
    assert e4 < 1e-3 and e4 / e8 > 16 and e8 / e16 > 16 and e16 < 3e-7


@pytest.mark.slow
def test_spatial_cantilever_reaches_1e9():
    (e64,) = _errors((64,), "reissner")
    assert e64 < 1e-9


def test_moments_that_do_no_work_on_the_cable_are_rejected():
    """M_x and M_y act on r_Y and r_Z, which a cable does not have: before, they were silently ignored."""
    beam = ac.Beam("cable3d", L, H, W, 2)
    with pytest.raises(ValueError, match="^value: element 'cable3d' has no section gradients"):
        ac.Model(beam, ac.isotropic(E, 0.0), [CLAMP], [ac.PointMoment(L, (0.0, 1.0, 0.0))])
    ac.Model(beam, ac.isotropic(E, 0.0), [CLAMP], [ac.PointMoment(L, (0.0, 0.0, 1.0))])  # M_z applies


def test_largest_strain_of_the_spatial_cable_is_the_planar_one():
    """The result sanity (largest strain) once assumed a planar cable and failed on cable3d."""

    def solve(element: str, force, moment):
        el = ac.get_element(element)
        model = ac.Model(
            ac.Beam(el, L, H, W, 4),
            ac.Material("isotropic" if el.dim == 3 else "plane_stress", E, 0.0),
            [CLAMP],
            [ac.PointForce(L, force), ac.PointMoment(L, moment)],
        )
        return ac.solve_static(model, ac.Newton())

    planar = solve("cable", (0.5 * EI, -2.0 * EI), 1.0 * EI)
    spatial = solve("cable3d", (0.5 * EI, -2.0 * EI, 0.0), (0.0, 0.0, 1.0 * EI))
    assert planar.max_strain > 1e-3
    assert spatial.max_strain == pytest.approx(planar.max_strain, rel=1e-9)


def test_a_clamped_spatial_cable_is_held():
    """Turning a straight centreline-only cable about its own axis moves no coordinate: no motion is left
    free by a clamp (the support check once warned of a free rotation about x)."""
    import warnings

    from ancf_casadi.diagnostics import free_rigid_motions

    model = ac.Model(ac.Beam("cable3d", L, H, W, 4), ac.Material("isotropic", E, 0.0), [CLAMP], [])
    assert free_rigid_motions(model) == ()
    pinned = ac.Model(ac.Beam("cable3d", L, H, W, 4), ac.Material("isotropic", E, 0.0), [ac.Pin(0.0)], [])
    assert free_rigid_motions(pinned) == ("rotation about y", "rotation about z")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tip("cable3d", 2, "green", (0.0, -0.1 * EI, 0.0))

"""Properties every element must have, checked over the whole registry."""

import casadi as ca
import numpy as np
import pytest
from conftest import ALL_ELEMENTS, law_for

import ancf_casadi as ac
from ancf_casadi.kernels.coordinates import Coordinate
from ancf_casadi.kernels.kernel import element_kernel, strain_energy
from ancf_casadi.kernels.shapes import shape_function
from ancf_casadi.model.dofs import DofMap

GEOM = [0.2, 0.03, 0.02]  # element length, height, width: deliberately not 1
MAT = [2e11, 0.3, 0.85]


def _shape_expr(el):
    xi, y, z = ca.SX.sym("xi"), ca.SX.sym("Y"), ca.SX.sym("Z")
    s = ca.vertcat(*el.shape(xi, y, z, *GEOM))
    return xi, y, z, s


def _element_ref(el):
    return DofMap(ac.Beam(el, GEOM[0], GEOM[1], GEOM[2], 1)).reference()


def _rotation(dim, rng):
    if dim == 2:
        a = 2.3
        return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def _apply(el, q, R, t):
    """Rigid motion of element coordinates: positions R r + t, every gradient R g."""
    qm = q.reshape(-1, el.dim).copy()
    qm = qm @ R.T
    for n in range(el.nodes):
        k = n * el.coords_per_node + el.coordinates.index("r")
        qm[k] += t
    return qm.ravel()


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_nodal_interpolation(el):
    """Each named coordinate functional picks exactly its own shape function (delta_ij)."""
    xi, y, z, s = _shape_expr(el)
    L, h, w = GEOM
    table = np.zeros((el.n_shape, el.n_shape))
    for node in range(el.nodes):
        for c, coord in enumerate(el.parsed):
            expr = s
            for var, count, scale in (
                (xi, coord.derivative[0], 1 / L),
                (y, coord.derivative[1], 1),
                (z, coord.derivative[2], 1),
            ):
                for _ in range(count):
                    expr = ca.jacobian(expr, var) * scale
            f = ca.Function("f", [xi, y, z], [expr])
            table[node * el.coords_per_node + c] = np.array(f(float(node), coord.at[0] * h, coord.at[1] * w)).ravel()
    np.testing.assert_allclose(table, np.eye(el.n_shape), atol=1e-12)


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_partition_of_unity_and_reference_field(el, rng):
    """Position shape functions sum to one, and the reference coordinates reproduce r = (X, Y, Z)
    (on the centreline only for an element without a section, such as a cable)."""
    S = shape_function(el)
    q0 = _element_ref(el)
    pos_idx = [n * el.coords_per_node + el.coordinates.index("r") for n in range(el.nodes)]
    L, h, w = GEOM
    for _ in range(10):
        xi, eta, zeta = rng.uniform(0, 1), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)
        if el.dim == 2:
            zeta = 0.0
        if not el.has_section:
            eta = zeta = 0.0
        s = np.array(S(xi, eta * h, zeta * w, GEOM)[0]).ravel()
        assert abs(s[pos_idx].sum() - 1.0) < 1e-13
        r = np.kron(s[None, :], np.eye(el.dim)) @ q0
        np.testing.assert_allclose(r, [xi * L, eta * h, zeta * w][: el.dim], atol=1e-14)


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_shape_derivatives_match_finite_differences(el, rng):
    S = shape_function(el)
    L, h, w = GEOM
    xi, y, z = 0.37, 0.21 * h, (-0.13 * w if el.dim == 3 else 0.0)
    _, sx, sy, sz = (np.array(v).ravel() for v in S(xi, y, z, GEOM))
    d = 1e-6
    f = lambda a, b, c: np.array(S(a, b, c, GEOM)[0]).ravel()  # noqa: E731
    np.testing.assert_allclose(sx, (f(xi + d, y, z) - f(xi - d, y, z)) / (2 * d * L), rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(sy, (f(xi, y + d * h, z) - f(xi, y - d * h, z)) / (2 * d * h), rtol=1e-6, atol=1e-7)
    if el.dim == 3:
        np.testing.assert_allclose(sz, (f(xi, y, z + d * w) - f(xi, y, z - d * w)) / (2 * d * w), rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_reference_configuration_is_unstressed(el):
    k = element_kernel(el, law_for(el))
    u0 = np.zeros(el.n_dofs)
    U, g = k.gradient(u0, GEOM, MAT)
    assert float(U) == 0.0
    assert np.max(np.abs(np.array(g))) == 0.0


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_energy_invariant_under_rigid_motion(el, rng):
    """Translate, and rotate positions and gradients together by a large angle: the energy is unchanged."""
    k = element_kernel(el, law_for(el))
    q0 = _element_ref(el)
    q = q0 + 0.02 * rng.normal(size=el.n_dofs)
    U = float(k.energy(q - q0, GEOM, MAT))
    assert U > 0
    R = _rotation(el.dim, rng)
    moved = _apply(el, q, R, rng.normal(size=el.dim))
    assert abs(float(k.energy(moved - q0, GEOM, MAT)) - U) <= 1e-9 * U
    # a rigid motion of the reference itself stores no energy
    rigid = _apply(el, q0, R, rng.normal(size=el.dim))
    assert abs(float(k.energy(rigid - q0, GEOM, MAT))) <= 1e-9 * U


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_tangent_symmetric_and_gradient_matches_finite_differences(el, rng):
    k = element_kernel(el, law_for(el))
    u = 0.01 * rng.normal(size=el.n_dofs)
    H = np.array(k.hessian(u, GEOM, MAT))
    np.testing.assert_allclose(H, H.T, rtol=0, atol=1e-10 * np.abs(H).max())
    _, g = k.gradient(u, GEOM, MAT)
    g = np.array(g).ravel()
    d = 1e-6
    fd = np.array(
        [
            (float(k.energy(u + d * e, GEOM, MAT)) - float(k.energy(u - d * e, GEOM, MAT))) / (2 * d)
            for e in np.eye(el.n_dofs)
        ]
    )
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-6 * np.abs(g).max())
    # and the Hessian against differences of the gradient
    fdH = np.column_stack(
        [
            (
                np.array(k.gradient(u + d * e, GEOM, MAT)[1]).ravel()
                - np.array(k.gradient(u - d * e, GEOM, MAT)[1]).ravel()
            )
            / (2 * d)
            for e in np.eye(el.n_dofs)
        ]
    )
    np.testing.assert_allclose(H, fdH, rtol=1e-5, atol=1e-5 * np.abs(H).max())


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_declared_quadrature_is_exact(el, rng):
    """The declared Gauss rule integrates a polynomial energy exactly: two more points change nothing.  The
    cables' curvature is rational: there the rule is accurate to 1e-6 at strains of about a percent."""
    law = law_for(el)
    u = (0.05 if el.energy_density is None else 0.01) * rng.normal(size=el.n_dofs)
    exact = float(strain_energy(el, law)(u, GEOM, MAT))
    richer = float(strain_energy(el, law, tuple(n + 2 for n in el.quadrature))(u, GEOM, MAT))
    polynomial = el.energy_density is None or hasattr(el.energy_density, "rules")
    assert abs(exact - richer) <= (1e-12 if polynomial else 1e-6) * abs(richer)


@pytest.mark.parametrize("el", ALL_ELEMENTS, ids=lambda e: e.name)
def test_mass_matrix_spd_and_beam_mass(el):
    rho = 7800.0
    beam = ac.Beam(el, 1.0, 0.05, 0.02, 3)
    law = law_for(el)
    model = ac.Model(beam, ac.Material(law, 2e11, 0.3, density=rho))
    M = np.array(ca.densify(model.mass))
    np.testing.assert_allclose(M, M.T, atol=0)
    assert np.linalg.eigvalsh(M).min() > 0
    dofs = model.dofs
    for axis in range(el.dim):
        t = np.zeros(dofs.n_dofs)
        for node in range(beam.n_nodes):
            t[dofs.index(node, "r", axis)] = 1.0
        # a unit rigid translation: kinetic-energy form gives the beam's mass
        assert abs(t @ M @ t - rho * beam.volume) <= 1e-12 * rho * beam.volume


def test_coordinate_names_parse_and_reject():
    c = Coordinate.parse("r_Y-")
    assert c.derivative == (0, 1, 0) and c.at == (-0.5, 0.0)
    assert Coordinate.parse("r_YZ").derivative == (0, 1, 1)
    for bad in ("q", "r_Q", "r_XY+"):
        with pytest.raises(ValueError, match="coordinate"):
            Coordinate.parse(bad)

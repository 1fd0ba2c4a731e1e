"""Shape-function building blocks shared by the elements, and shape functions as casadi Functions.

The element modules combine the cubic Hermite polynomials along the axis with the transverse terms of
their own kinematics; :func:`shape_function` turns an element's declaration into a casadi ``Function``
returning the shape functions and their first derivatives with respect to X, Y, Z at a point.
"""

from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from ancf_casadi.kernels.element import Element


def hermite(xi, length):
    """Cubic Hermite polynomials on [0, 1]: (H1, H2, H3, H4), H2 and H4 scaled by the length."""
    return (
        1 - 3 * xi**2 + 2 * xi**3,
        length * (xi - 2 * xi**2 + xi**3),
        3 * xi**2 - 2 * xi**3,
        length * (-(xi**2) + xi**3),
    )


def linear(xi):
    """Linear Lagrange polynomials on [0, 1]: (1 - xi, xi)."""
    return (1 - xi, xi)


@cache
def shape_function(element: Element) -> ca.Function:
    """``S(xi, Y, Z, geom) -> (S, dS/dX, dS/dY, dS/dZ)``, each a row of length ``element.n_shape``.

    ``geom = [L, h, w]`` (element length, height, width) is a symbolic input, so one Function serves every
    mesh and section.
    """
    xi, y, z = ca.SX.sym("xi"), ca.SX.sym("Y"), ca.SX.sym("Z")
    geom = ca.SX.sym("geom", 3)
    length, height, width = geom[0], geom[1], geom[2]
    s = ca.vertcat(*element.shape(xi, y, z, length, height, width)).T
    if s.numel() != element.n_shape:
        raise ValueError(
            f"shape: element {element.name!r} returns {s.numel()} shape functions, expects {element.n_shape}"
        )
    ds_dx = ca.jacobian(s, xi).T / length
    ds_dy = ca.jacobian(s, y).T
    ds_dz = ca.jacobian(s, z).T
    return ca.Function(
        f"S_{element.name}",
        [xi, y, z, geom],
        [s, ds_dx, ds_dy, ds_dz],
        ["xi", "Y", "Z", "geom"],
        ["S", "S_X", "S_Y", "S_Z"],
    )


def shape_values(element: Element, geom, xi: float, y: float = 0.0, z: float = 0.0) -> tuple[np.ndarray, ...]:
    """Numeric (S, S_X, S_Y, S_Z) at one point, each of length ``element.n_shape``."""
    out = shape_function(element)(xi, y, z, geom)
    return tuple(np.asarray(o).ravel() for o in out)


def expand(values: np.ndarray, dim: int) -> np.ndarray:
    """The (dim, dim * n_shape) matrix ``[v_1 I, v_2 I, ...]`` of paper Eq. 3 for shape values ``v``."""
    return np.kron(values[None, :], np.eye(dim))


@cache
def shape_derivative(element: Element, order: tuple[int, int, int]) -> ca.Function:
    """``(xi, Y, Z, geom) -> d^(a+b+c) S / dX^a dY^b dZ^c`` (a row of length ``element.n_shape``)."""
    xi, y, z = ca.SX.sym("xi"), ca.SX.sym("Y"), ca.SX.sym("Z")
    geom = ca.SX.sym("geom", 3)
    expr = ca.vertcat(*element.shape(xi, y, z, geom[0], geom[1], geom[2])).T
    for var, count, scale in ((xi, order[0], 1 / geom[0]), (y, order[1], 1), (z, order[2], 1)):
        for _ in range(count):
            expr = ca.jacobian(expr, var).T * scale
    return ca.Function(f"dS_{element.name}_{''.join(map(str, order))}", [xi, y, z, geom], [expr])


def quintic_hermite(xi, length):
    """Quintic Hermite polynomials on [0, 1] for (value, slope, second derivative) at each end; slopes
    scaled by the length, second derivatives by its square."""
    return (
        1 - 10 * xi**3 + 15 * xi**4 - 6 * xi**5,
        length * (xi - 6 * xi**3 + 8 * xi**4 - 3 * xi**5),
        length**2 * (xi**2 / 2 - 3 * xi**3 / 2 + 3 * xi**4 / 2 - xi**5 / 2),
        10 * xi**3 - 15 * xi**4 + 6 * xi**5,
        length * (-4 * xi**3 + 7 * xi**4 - 3 * xi**5),
        length**2 * (xi**3 / 2 - xi**4 + xi**5 / 2),
    )

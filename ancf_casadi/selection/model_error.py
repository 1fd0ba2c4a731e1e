"""The physics a model selection rates its candidates against, and a cable's model error relative to it.

A selection compares candidates of different families, which converge to different limits; its error
estimates refer to one physics, named in the choice (``Choice.physics``):

* ``"continuum"`` (``section="auto"`` or ``"deformable"``): the plane-stress (spatial: 3D) St. Venant–Kirchhoff
  continuum that the shear-deformable and continuum elements (NE, NE-ANS, Shen, ...) converge to.  Their
  error is the discretisation estimate alone.  A cable (Euler–Bernoulli, no section) converges to the rod,
  whose distance from the continuum is the cable's *model error*, estimated relative to the quantity as
  ``phi + strain``:

  - ``phi = E h^2 / (4 k G L^2)``: the Timoshenko shear-to-bending tip deflection ratio of a cantilever;
  - ``strain = C mean((h kappa)^2)`` over the length, ``kappa`` the cable's curvature (per element, from the
    turn of r_X between its nodes, of the cable's own solution): the section's finite bending strain, which
    the continuum's St. Venant–Kirchhoff law stiffens and the rod's curvature energy does not.  ``C = 1/4``
    is measured on the roll-up (tip moment 2 pi EI / L, h/L = 0.01: mean (h kappa)^2 = 3.95e-3; the continuum's tip,
    the moment on the section, 1.07e-3 L from the Green rod's, of which phi = 7.6e-5, which the
    selection adds).

  Measured (converged meshes, ``studies/data/work_precision_references.csv``): Table 2 beam, the cable's
  tip 8.4e-5 relative from the continuum's, estimate 7.6e-5; Table 5 beam 18 %, estimate 19 %; elastica
  P L^2/EI = 10, 1.08e-4, estimate 1.66e-4 (phi 7.6e-5 + strain 9.0e-5); roll-up 1.07e-3, estimate 1.07e-3.

A cable's discretisation estimate also gets a *clamp layer* term, ``0.06 max|lambda - 1| / n`` (``lambda = |r_X|``
at the free nodes, n elements): the clamp fixes r_X = e_X, so the root cannot stretch as the rod does (under
the Green measure bending alone stretches it: ``EA eps = m^2 / EI``), an error of order h confined to the first
element that a three-mesh Richardson estimate does not see while the order-6 (cable5) term still dominates.
Measured against the Green rod (``analytic.solve_rod``): cable5 on the elastica converges as 1.47e-5 / n
relative from 16 to 64 elements (root stretch 1.65e-4: coefficient 0.089), on the roll-up as 1.4e-5 / n
(stretch 3.3e-4: 0.043); 0.06 is their geometric mean, within a factor 1.5 of both.

* ``"rod"`` (``section="rigid"``): the Euler–Bernoulli rod in the material's strain measure (the Green rod
  by default, :func:`ancf_casadi.analytic.solve_rod`), the limit of the cables; only cables are candidates
  and their model error is zero.
"""

from __future__ import annotations

import numpy as np

STRAIN_COEFF = 0.25
LAYER_COEFF = 0.06
CONTINUUM, ROD = "continuum", "rod"


def physics_record(section: str, model) -> dict:
    """What the selection's error estimates refer to (the ``physics`` entry of the ``model`` record)."""
    if section == "rigid":
        measure = model.material.measure.value
        return {
            "name": ROD,
            "description": f"Euler–Bernoulli rod, {measure} strain measure (the cables' limit)",
            "cable_model_error": "none",
        }
    law = "3D" if model.beam.dim == 3 else "plane-stress"
    return {
        "name": CONTINUUM,
        "description": f"{law} St. Venant–Kirchhoff continuum (the shear-deformable elements' limit)",
        "cable_model_error": f"shear ratio E h^2 / (4 k G L^2) + {STRAIN_COEFF:g} mean((h kappa)^2)",
    }


def shear_ratio(model) -> float:
    """phi = E h^2 / (4 k G L^2): the cantilever's shear-to-bending tip deflection ratio (relative)."""
    m, b = model.material, model.beam
    G = m.E / (2.0 * (1.0 + m.nu))
    return m.E * b.height**2 / (4.0 * m.shear_factor * G * b.length**2)


def bending_strain_ratio(model, q) -> float:
    """``C mean((h kappa)^2)`` of a planar cable's nodal coordinates ``q`` (full vector): the turn of r_X
    from its reference between the nodes of each element over its length (the change of curvature, which
    strains the section), averaged over the elements."""
    b = model.beam
    theta = [_tangent_angles(b, v) for v in (q, model.q_ref)]
    kappa = np.diff(theta[0] - theta[1]) / b.element_length
    return STRAIN_COEFF * float(np.mean((b.height * kappa) ** 2))


def _tangent_angles(beam, q) -> np.ndarray:
    """The angle of r_X at each node of a planar cable's nodal coordinates ``q`` (unwrapped)."""
    r_x = np.asarray(q, dtype=float).reshape(beam.n_nodes, -1, beam.element.dim)[:, 1, :2]
    return np.unwrap(np.arctan2(r_x[:, 1], r_x[:, 0]))


def clamp_layer_ratio(model, q) -> float:
    """``0.06 max|lambda - 1| / n`` of a planar cable's nodal coordinates ``q`` if the model has a clamp, else 0."""
    from ancf_casadi.model.constraints import Clamp

    if not any(isinstance(c, Clamp) for c in model.constraints):
        return 0.0
    b = model.beam
    nodes = np.asarray(q, dtype=float).reshape(b.n_nodes, -1, b.element.dim)
    stretch = np.linalg.norm(nodes[1:, 1, :], axis=1)
    return LAYER_COEFF * float(np.max(np.abs(stretch - 1.0))) / b.n_elements


def static_strain_ratio(model) -> float:
    """:func:`bending_strain_ratio` of the cable's static solution at full load (Newton)."""
    return cable_terms(model)[0]


def cable_terms(model) -> tuple[float, float]:
    """(:func:`bending_strain_ratio`, :func:`clamp_layer_ratio`) of the cable's static solution at full load."""
    from ancf_casadi.solvers.statics import Newton, solve_static

    q = solve_static(model, Newton()).q
    return bending_strain_ratio(model, q), clamp_layer_ratio(model, q)

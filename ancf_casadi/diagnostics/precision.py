"""Double precision against the mesh: the round-off floor of the scaled residual, before any graph is built.

The solvers work on the scaled gradient ``s D R`` (``s = L / (E I)``, ``D`` the coordinate scales: L for
positions, 1 for gradients), where a value of 1 is a generalised force of ``E I / L^2``.  Its round-off is
at most ``eps`` times the largest row sum of the scaled tangent, which grows with the stiffest term of one
element: the bending stiffness ``E I / l_e^3`` of the cables, as ``n^3`` (1.1e-5 at 1000 slender ``cable``
elements, 1.1e-2 at 10^4, 1.3 at 5 x 10^4, 11 at 10^5), the shear and axial stiffness ``G A / l_e`` of NE,
as ``n`` (1.4e-6 at 10^4).  The estimate takes one element's Hessian at the reference (the kernel is built
once per element type anyway) and doubles its largest scaled row sum for the two elements that meet at a
node; it equals the IPOPT solver's ``roundoff_floor`` of the assembled tangent.

A floor above the solver's tolerance does not make the solution wrong: it says that the residual cannot
verify it.  Measured on the slender cantilever (L = 1, h = 0.01, P L^2 / EI = 0.06) with Newton on the LDL^T
factorisation, the residual stays at about 1/80 of the estimate while the Newton step converges (accepted on
the step criterion, :class:`ancf_casadi.solvers.statics.Newton`).  What fails first is the Newton step
(``benchmarks/bench_precision.py``): the tangent's condition grows as n^4 and, at the deformed state, the
LDL^T step in double (second Newton step, tip component) is off by 2 % of itself at 10^4 elements, 30 % at
2 x 10^4, 5 times its size at 5 x 10^4 and 90 times at 10^5 (against the step from the tangent in extended
precision), so that plain Newton converges ever more slowly and wanders from
7 x 10^4 elements on (estimate 3.7).  Where :mod:`ancf_casadi.solvers.refine` applies (the planar ``cable``, Newton
on LDL^T) the step is refined against the tangent in extended precision and 10^5 elements (estimate 10.7)
converge to the tip of 10^3 elements to 1e-11: the bound is then ``MAX_FLOOR_REFINED``, the largest measured
mesh, not beyond; for every other element and solver it stays ``MAX_FLOOR``.  Above the bound a static solve
is refused (``ValueError`` naming ``n_elements``); above ``WARN_FLOOR`` it warns that the result is accepted
on the step, not on the residual.  (Sparse LU with pivoting, ``csparse``, gives up earlier: its step is noise
at 3 x 10^4 elements.)
"""

from __future__ import annotations

import warnings

import numpy as np

from ancf_casadi.diagnostics.extended import covers
from ancf_casadi.diagnostics.scaling import energy_scale
from ancf_casadi.diagnostics.size import SizeWarning
from ancf_casadi.kernels.preintegration import select_kernel

MAX_FLOOR = 1.5
MAX_FLOOR_REFINED = 12.0  # 10^5 planar cables (estimate 10.7) measured; beyond, not
WARN_FLOOR = 0.1


def roundoff_estimate(model) -> float:
    """Estimated round-off floor of the scaled residual (in units of ``E I / L^2``), from one element."""
    beam, mat = model.beam, model.material
    kernel = select_kernel(beam.element, mat.law, measure=mat.measure, integration=model.integration)
    hess = np.abs(np.array(kernel.hessian(np.zeros(beam.element.n_dofs), beam.geom, mat.params)))
    d = model.dofs.scales()[model.dofs.element_dofs()[0]]
    s = energy_scale(model)
    rows = (hess * d[:, None] * d[None, :]).sum(axis=1) * s
    return float(2 * np.finfo(float).eps * rows.max())


def refined(model, solver=None) -> bool:
    """Whether the static solve of ``model`` by ``solver`` (``None``: not known yet) refines its Newton step in
    extended precision (:mod:`ancf_casadi.solvers.refine`: Newton on LDL^T where :func:`.extended.covers` the
    model)."""
    if solver is not None and getattr(solver, "linear_solver", None) not in ("auto", "ldl"):
        return False
    return covers(model)


def check_precision(model, solver=None) -> float:
    """Refuse (``ValueError`` naming ``n_elements``) a static model whose Newton step would be round-off; warn
    (:class:`SizeWarning`) where the residual's round-off exceeds loads of the order of ``WARN_FLOOR``, so the
    result is accepted on the step.  The bound is ``MAX_FLOOR_REFINED`` where the step is refined (``solver``:
    Newton on LDL^T, or not known), ``MAX_FLOOR`` otherwise.  Returns the estimate."""
    floor = roundoff_estimate(model)
    bound = MAX_FLOOR_REFINED if refined(model, solver) else MAX_FLOOR
    what = (
        f"{model.beam.n_elements} {model.beam.element.name} elements leave a round-off of about {floor:.1e} "
        "E I / L^2 in the residual (it grows with the stiffest term of one element, E I / l_e^3 for cables)"
    )
    if floor > bound:
        raise ValueError(
            f"n_elements: {what}; beyond {bound:g} even the Newton step is round-off (beyond double "
            "precision); use fewer or higher-order elements"
        )
    if floor > WARN_FLOOR:
        warnings.warn(
            f"n_elements: {what}; the residual cannot verify the solution, it is accepted on the Newton step",
            SizeWarning,
            stacklevel=3,
        )
    return floor

"""Model selection: the element family, the mesh and (for dynamics) the integrator and step that meet a
tolerance on a quantity of interest at the least CPU time.

The rule:

1. **Planar before spatial.** A spatial model whose loads, gravity and supports lie in the X–Y plane is
   solved with planar elements (plane stress with the same E, nu, density and shear factor).
2. **A cable where the section stays rigid.**  The estimates refer to one physics, reported as
   ``physics`` (:mod:`ancf_casadi.selection.model_error`): by default the continuum the shear-deformable elements
   converge to.  The Euler–Bernoulli cables (``cable5``, ``cable``) miss the shear flexibility and the
   section's finite strain; their model error relative to the quantity, ``phi + strain`` (the cantilever's
   shear-to-bending ratio ``E h^2 / (4 k G L^2)`` and ``mean((h kappa)^2) / 4`` of the cable's own
   solution), is added to their discretisation estimate, and so is the clamp's first-order layer; a cable
   is a candidate only while ``phi`` is below the tolerance, and the strain and layer terms are added once a
   cable meets it.  Measured: 8.4e-5 relative on the
   slender Table 2 beam (estimate 7.6e-5), 18 % on the thick Table 5 beam (19 %), 1.1e-4 on the elastica
   (1.7e-4), 1.07e-3 on the roll-up (1.07e-3).  ``section="rigid"`` asks for Euler–Bernoulli physics
   (the rod in the material's strain measure: cables only, no model error), ``"deformable"`` excludes
   cables.
3. **The mesh:** each family is refined from its coarsest useful mesh until the Richardson estimate
   (:mod:`ancf_casadi.selection.estimate`, the last three meshes, never two: on the elastica the cable5's two-mesh
   estimate with its nominal order 6 was 3.4x below the true error) is below ``SAFETY`` = 0.7 tol (on the
   thick Table 5 beam, NE 80, the true error was 1.19x the estimate, the order 1.10 still approaching 1).
   A continuum element's observed order above its asymptotic 2 is capped at 2 (pre-asymptotic: on the
   elastica the uncapped estimate at NE 166 was 2.1x optimistic).  An estimate that meets the tolerance is
   trusted only in the asymptotic range (the observed order within 25 % of the nominal one, or stable
   within 25 % over the last four meshes); otherwise one mesh twice as fine is solved and the mesh is rated
   by its distance from it (on the elastica against the rod: cable5 with 4 elements, estimate from 1, 2, 4
   6x too high, rated against 8 within 10 %).  The next mesh is the predicted ``n (e / (SAFETY
   tol))^(1/p)`` plus 5 %, within 1.25 to 4 times the current one (at most twice it while the meshes
   are not in the asymptotic range: on the roll-up NE 5/10/20 predicted 80, then 228, against 80 needed);
   a family stops once its CPU time exceeds that of a model that meets the tolerance.
4. **The cheapest wins:** of the candidates that meet the tolerance, the one with the least CPU time
   (process time, median of repeats for runs under 0.1 s) of building and solving its model.
5. **Dynamics** (``t_end`` given): with the element and mesh of the model (or of the static choice, when
   the scene has a static equilibrium), each integrator's step is halved from ``dt`` until the step-doubling
   estimate of the tip history meets the tolerance; the estimate rates the coarser run of each pair (its
   error dominates the difference: on the pendulum generalized-alpha's fine-run estimate was 3.3x
   optimistic before the asymptotic range, the coarse-run estimate within 1 %), and the coarser run is the
   candidate; the cheapest integrator and step win.

The saving is reported against the paper's fixed fine model, NE with 100 elements (statics) or the
model's mesh with generalized-alpha at the smallest step tried (dynamics).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import replace
from functools import partial

import numpy as np

from ancf_casadi.assembly.model import Model
from ancf_casadi.elements import get_element
from ancf_casadi.kernels.materials import Law
from ancf_casadi.kernels.preintegration import select_kernel
from ancf_casadi.model.mesh import Beam
from ancf_casadi.selection.estimate import NOMINAL_ORDER, Estimate, asymptotic, richardson, static_tip
from ancf_casadi.selection.model_error import cable_terms, physics_record, shear_ratio
from ancf_casadi.selection.records import SAFETY, Candidate, Choice, median_cpu, requested_tol
from ancf_casadi.selection.remesh import check_remeshable, planar_model, with_element
from ancf_casadi.selection.steps import choose_dynamic
from ancf_casadi.solvers.dynamics.registry import INTEGRATORS

__all__ = ["SAFETY", "Candidate", "Choice", "choose_model", "from_description", "median_cpu", "shear_ratio"]

RIGID_FAMILIES = (("cable5", 1), ("cable", 2))  # (element, coarsest mesh)
DEFORMABLE_FAMILIES = (("ne_ans", 5), ("ne", 5))
SPATIAL_FAMILIES = (("ne3d_eas", 5), ("shen", 5))
SECTIONS = ("auto", "rigid", "deformable")
# the static quantities by name (a function of the model is the other kind of quantity)
QUANTITIES = {"tip": "tip displacement", "tip displacement": "tip displacement"}
REFERENCE_MESH = 100


def from_description(desc: Mapping) -> Model:
    """A template model from a scene-like description: ``beam`` (a mapping with ``length``, ``height``,
    ``width`` and optionally ``element`` and ``elements``, or a :class:`Beam`), ``material``,
    ``constraints`` and ``loads`` (lists of the library's objects)."""
    for key in ("beam", "material"):
        if key not in desc:
            raise ValueError(f"{key}: the description needs a {key!r} entry")
    b = desc["beam"]
    if not isinstance(b, (Beam, Mapping)):
        raise ValueError(f"beam: a mapping with length, height and width, or a Beam, got {b!r}")
    if isinstance(b, Mapping):
        for key in ("length", "height", "width"):
            if key not in b:
                raise ValueError(f"beam.{key}: the beam description needs a {key!r} entry")
        b = Beam(b.get("element", "ne"), b["length"], b["height"], b["width"], b.get("elements", 10))
    return Model(b, desc["material"], desc.get("constraints", ()), desc.get("loads", ()))


def _on_fresh_copy(qfun: Callable, model: Model):
    """``qfun`` on a copy of ``model`` whose graphs are not built yet (the cost then includes the build)."""
    return qfun(replace(model))


def static_quantity(quantity) -> tuple[str, Callable]:
    """(name, function of the model) of a static quantity of interest: a name of :data:`QUANTITIES` or a
    function of the model; a ValueError naming ``quantity`` otherwise."""
    if callable(quantity):
        return getattr(quantity, "__name__", "quantity"), quantity
    if isinstance(quantity, str) and quantity in QUANTITIES:
        return QUANTITIES[quantity], static_tip
    known = ", ".join(repr(q) for q in QUANTITIES)
    raise ValueError(f"quantity: unknown quantity {quantity!r}; known: {known}, or a function of the model")


def choose_model(
    model_or_description: Model | Mapping,
    tol: float | None = None,
    rtol: float | None = None,
    quantity: str | Callable = "tip",
    section: str = "auto",
    max_elements: int = 320,
    repeats: int = 3,
    t_end: float | None = None,
    dt: float = 4e-3,
    integrators: tuple | None = None,
    min_dt: float = 1e-4,
) -> Choice:
    """The cheapest model that meets ``tol`` (absolute, units of the quantity) or ``rtol`` (relative to
    the quantity's norm) on ``quantity``; see the module documentation for the rule.  With ``t_end`` the
    choice is dynamic (integrator and step for the tip history over [0, t_end])."""
    check_arguments(tol, rtol, quantity, section, max_elements, repeats, t_end, dt, integrators, min_dt)
    if isinstance(model_or_description, Model):
        template = model_or_description
    elif isinstance(model_or_description, Mapping):
        template = from_description(model_or_description)
    else:
        raise ValueError(f"model_or_description: expected a Model or a mapping, got {type(model_or_description)}")
    if t_end is not None:
        return choose_dynamic(template, tol, rtol, t_end, dt, integrators, min_dt, repeats)
    check_remeshable(template)
    return _choose_static(template, tol, rtol, quantity, section, max_elements, repeats)


def _positive(name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: must be a positive number, got {value!r}")


def check_arguments(tol, rtol, quantity, section, max_elements, repeats, t_end, dt, integrators, min_dt) -> None:
    """The arguments of :func:`choose_model`, each refusal a ValueError naming the argument."""
    if (tol is None) == (rtol is None):
        raise ValueError("tol: give exactly one of tol (absolute) and rtol (relative)")
    _positive("tol" if tol is not None else "rtol", tol if tol is not None else rtol)
    if not isinstance(section, str) or section not in SECTIONS:
        raise ValueError(f"section: must be one of {SECTIONS}, got {section!r}")
    if not callable(quantity):
        static_quantity(quantity)
    for name, value, least in (("max_elements", max_elements, 2), ("repeats", repeats, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < least:
            raise ValueError(f"{name}: must be an integer >= {least}, got {value!r}")
    if t_end is None:
        return
    _positive("t_end", t_end)
    _positive("dt", dt)
    _positive("min_dt", min_dt)
    if dt > t_end:
        raise ValueError(f"dt: must lie in (0, t_end = {t_end}], got {dt!r}")
    if min_dt * (1 - 1e-9) > dt / 2:  # the step-doubling estimate needs the pair dt, dt / 2
        raise ValueError(f"min_dt: must not exceed dt / 2 = {dt / 2:g} (the estimate halves dt), got {min_dt!r}")
    kinds = tuple(INTEGRATORS.values())
    if integrators is not None and (
        not isinstance(integrators, (tuple, list))
        or not integrators
        or not all(isinstance(i, kinds) for i in integrators)
    ):
        raise ValueError(f"integrators: a tuple of integrators ({', '.join(INTEGRATORS)}), got {integrators!r}")


def _families(template: Model, section: str) -> tuple[Model, list[tuple[str, int, bool]]]:
    spatial = template.beam.dim == 3
    if spatial:
        try:
            template, spatial = planar_model(template), False
        except ValueError:
            pass
    if spatial:
        if section == "rigid":
            raise ValueError("section: 'rigid' needs a planar scene (no spatial cable is a candidate)")
        return template, [(e, n, False) for e, n in SPATIAL_FAMILIES]
    fams = [] if section == "deformable" else [(e, n, True) for e, n in RIGID_FAMILIES]
    return template, fams + ([] if section == "rigid" else [(e, n, False) for e, n in DEFORMABLE_FAMILIES])


def _choose_static(template, tol, rtol, quantity, section, max_elements, repeats) -> Choice:
    name, qfun = static_quantity(quantity)
    template, families = _families(template, section)
    phi = 0.0 if section == "rigid" else shear_ratio(template)
    physics = physics_record(section, template)
    candidates: list[Candidate] = []
    best: tuple[float, Candidate, Estimate | None, Model] | None = None
    for element, n0, rigid in families:
        model_rel = phi if rigid else 0.0
        if rtol is not None and model_rel >= rtol:
            continue  # the family's model error alone misses the tolerance
        el = get_element(element)
        select_kernel(el, Law.ISOTROPIC if el.dim == 3 else Law.PLANE_STRESS)  # built once, not a candidate's cost
        found, won = _refine(template, element, n0, rigid, model_rel, (tol, rtol, name, qfun, section),
                             max_elements, repeats, best[0] if best else math.inf)  # fmt: skip
        candidates += found
        if won is not None and (best is None or won[0] < best[0]):
            best = won
    reference = _reference_static(template, qfun, repeats)
    bound = requested_tol(tol, rtol)
    if best is None:
        last = min(candidates, key=lambda c: c.estimated_error)
        m = with_element(template, last.element, last.n_elements)
        return Choice(last.element, last.n_elements, None, None, last.estimated_error, bound, name,
                      m, None, tuple(candidates), reference, met=False, physics=physics)  # fmt: skip
    cpu, cand, est, m = best
    reference["saving"] = reference["cpu_s"] / cpu if cpu > 0 else math.inf
    return Choice(cand.element, cand.n_elements, None, None, cand.estimated_error, bound, name, m, est,
                  tuple(candidates), reference, physics=physics)  # fmt: skip


def _refine(template, element, n0, rigid, model_rel, request, max_elements, repeats, best_cpu):
    """Refine one family from ``n0`` until a mesh meets the tolerance (see the module documentation); returns
    its candidates and the winner ``(cpu, candidate, estimate, model)`` or None.  A mesh that meets it while
    the meshes are not yet in the asymptotic range (:func:`ancf_casadi.selection.estimate.asymptotic`) is rated again
    by its distance from one mesh twice as fine (``refers_to="previous"``) before it is offered."""
    tol, rtol, name, qfun, section = request
    nominal = NOMINAL_ORDER.get(element, 2)
    cap = None if rigid else nominal
    meshes, values, out = [], [], []
    n, strained, pending = n0, False, None
    while n <= max_elements:
        m = with_element(template, element, n)
        cpu, value = median_cpu(partial(_on_fresh_copy, qfun, m), repeats)
        meshes.append(n)
        values.append(np.asarray(value, dtype=float))
        scale = float(np.linalg.norm(values[-1]))
        limit = tol if tol is not None else rtol * scale
        if pending is not None:  # the previous mesh, rated by its distance from this one
            pm, pcpu, layer = pending
            est = richardson(meshes[-3:], values[-3:], nominal, name, max_order=cap, refers_to="previous")
            err = est.estimated_error + (model_rel + layer) * est.scale
            cand = Candidate(element, meshes[-2], None, None, err, pcpu, err <= SAFETY * limit, model_rel * est.scale)
            out.append(cand)
            if cand.meets:
                return out, (pcpu, cand, est, pm)
            pending = None
        est, err, layer = None, math.inf, 0.0
        if len(meshes) >= 3:  # an observed order: with two meshes the cable5's nominal 6 can be 3x optimistic
            est = richardson(meshes[-3:], values[-3:], nominal, name, max_order=cap)
            err = est.estimated_error + model_rel * est.scale
        meets = err <= SAFETY * limit
        if meets and rigid and est is not None:  # the cable's terms from its solution
            strain, layer = cable_terms(m)
            if section == "auto" and not strained:
                model_rel, strained = model_rel + strain, True  # the section's finite strain, once
            err = est.estimated_error + (model_rel + layer) * est.scale
            meets = err <= SAFETY * limit
        if meets and not asymptotic(meshes, values, nominal) and 2 * n <= max_elements:
            pending, n = (m, cpu, layer), 2 * n  # not trusted yet: refine once more before reporting
            continue
        cand = Candidate(element, n, None, None, err, cpu, meets, model_rel * scale)
        out.append(cand)
        if meets:
            return out, (cpu, cand, est, m)
        if (rigid and model_rel * scale >= SAFETY * limit) or cpu > best_cpu:
            break  # the model error alone misses the tolerance, or the family costs more than a winner
        n = _next_mesh(n, est, err, SAFETY * limit)
        if not asymptotic(meshes, values, nominal):  # a pre-asymptotic estimate predicts no mesh: double
            n = min(n, 2 * meshes[-1])
    return out, None


def _next_mesh(n: int, est: Estimate | None, err: float, target: float) -> int:
    if est is None or not math.isfinite(err) or err <= 0:
        return 2 * n
    predicted = n * (err / target) ** (1.0 / est.order) * 1.05
    return int(math.ceil(min(max(predicted, 1.25 * n), 4.0 * n)))


def _reference_static(template: Model, qfun, repeats: int) -> dict:
    element = "ne" if template.beam.dim == 2 else "shen"
    m = with_element(template, element, REFERENCE_MESH)
    cpu, _ = median_cpu(lambda: qfun(replace(m)), repeats)
    return {"element": element, "n_elements": REFERENCE_MESH, "cpu_s": cpu}

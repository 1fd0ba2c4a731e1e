"""The candidate models of the selection: the user's model with its element and mesh changed, and the
planar form of a spatial model loaded and supported in the X–Y plane.  Everything else of the model (the
beam's reference geometry and section, supports, loads of any kind, hub inertias, the kernel options)
carries over; a model the selection cannot remesh is refused with a ValueError naming what it lacks."""

from __future__ import annotations

from dataclasses import replace

from ancf_casadi.assembly.model import Model
from ancf_casadi.elements import get_element
from ancf_casadi.kernels.materials import Law, Material
from ancf_casadi.model.constraints import Symmetry
from ancf_casadi.model.geometry import Curve
from ancf_casadi.model.loads import MomentFormulation, PointMoment
from ancf_casadi.model.mesh import Beam


def check_remeshable(model: Model) -> None:
    """A ValueError naming ``beam`` or ``geometry`` if the selection cannot change the model's mesh: a
    structure of several members, or a :class:`~ancf_casadi.model.geometry.Curve` (its points are its mesh)."""
    if not isinstance(model.beam, Beam):
        raise ValueError(
            f"beam: the selection meshes a single Beam; a {type(model.beam).__name__} of members is not "
            "supported (give each member's element and mesh)"
        )
    if isinstance(model.beam.geometry, Curve):
        raise ValueError(
            "geometry: a Curve's points are its mesh, so the selection cannot refine it; give a Straight or an "
            "Arc geometry, or choose the mesh yourself"
        )


def with_element(template: Model, element: str, n: int) -> Model:
    """``template`` meshed with ``n`` elements of ``element``, its geometry kept; a moment on the section
    (``"section"``) becomes one on r_X for an element without a section (a cable's section stays normal to
    r_X: the same turn)."""
    check_remeshable(template)
    assert isinstance(template.beam, Beam)
    el = get_element(element)
    threads = 2 if template.beam.dim == 3 else 1
    loads = template.loads
    if not el.has_section:
        loads = tuple(on_centreline(ld) for ld in loads)
    beam = replace(template.beam, element=el, n_elements=n)
    return replace(template, beam=beam, loads=loads, threads=threads)


def on_centreline(load):
    """``load``, a moment on the section made a moment on r_X."""
    if isinstance(load, PointMoment) and load.formulation is MomentFormulation.SECTION:
        return replace(load, formulation=MomentFormulation.ROTATION)
    return load


def planar_model(model: Model) -> Model:
    """The planar copy of a spatial model loaded and supported in the X–Y plane, with NE elements (plane
    stress with the same E, nu, density and shear factor; the mirror symmetry about Z = 0 left out, every
    load by its ``planar()``); a ValueError if it is not in the plane, naming the load kind that leaves it
    or has no planar form."""
    check_remeshable(model)
    assert isinstance(model.beam, Beam)
    loads = []
    for ld in model.loads:
        if getattr(ld, "value", None) is None:
            raise ValueError(f"loads: the {ld.kind!r} load has a time history: no static model to choose")
        convert = getattr(ld, "planar", None)
        if convert is None:
            raise ValueError(f"loads: the {ld.kind!r} load has no planar form (no planar() method)")
        loads.append(convert())
    geometry = model.beam.reference_geometry
    d3 = geometry.station(0.0).d3
    if abs(d3[0]) > 1e-12 or abs(d3[1]) > 1e-12:
        raise ValueError("geometry: the section's direction d2 leaves the X–Y plane; the model is not planar")
    m = model.material
    mat = Material(Law.PLANE_STRESS, m.E, m.nu, m.density, m.shear_factor, m.measure)
    constraints = tuple(c for c in model.constraints if not isinstance(c, Symmetry))
    beam = replace(model.beam, element=get_element("ne"))
    return replace(model, beam=beam, material=mat, constraints=constraints, loads=tuple(loads))

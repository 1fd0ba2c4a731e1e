"""The model: a beam, its material, supports and loads, exposed as pure casadi Functions.

Unknowns ``x`` are the displacements of the free nodal coordinates from the straight reference (the
supported components eliminated): ``q = q_ref + P x``.  Working in displacements keeps the round-off of the
strains proportional to the strains themselves.  Every Function takes ``(x, lam, mat)``: the load
factor ``lam`` scales every load and ``mat = [E, nu, k_s]`` is the material, both symbolic, so one
graph serves a whole load path or parameter sweep.  The model holds no solver state.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from .assembly import Scatter, mass_matrix, point_matrix
from .constraints import Clamp, Pin, Prescribed, RotatingClamp, Symmetry
from .dofs import DofMap
from .energies import check_measure
from .kernel import element_kernel
from .loads import Gravity, PointForce, PointMoment
from .materials import Material
from .mesh import Beam
from .rotation import section_angle
from .shapes import expand, shape_values


@dataclass(frozen=True)
class ModelFunctions:
    """The casadi Functions of a model; inputs ``(x, lam, mat)`` unless said otherwise."""

    potential: ca.Function  # -> total potential energy U - lam W (conservative part)
    residual: ca.Function  # -> R = dU/dx - lam (dW/dx + P^T Q)
    tangent: ca.Function  # -> K = dR/dx, sparse
    strain_energy: ca.Function  # -> U
    newton_step: ca.Function  # -> (R, dx) with K dx = -R (sparse LU)
    # the same with the supported coordinates' displacements ``up`` (in ``Model.fixed`` order) as an input,
    # for prescribed motions, each ``(x, up, lam, mat)``: -> (U, W) with W the loads' work at lam = 1;
    # -> R; -> K.  Separate Functions, so that evaluating one does not pay for the others.
    energy_up: ca.Function
    residual_up: ca.Function
    tangent_up: ca.Function


@dataclass(frozen=True)
class Model:
    """A beam model.  Validates all input on construction, before any graph is built.

    Args:
        beam: the meshed beam.
        material: its material (the law must match the element's dimension).
        constraints: clamps and pins.
        loads: point forces, point moments and gravity, all scaled by the load factor.
        threads: evaluate the element kernels on this many threads (worth it for large elements such as
            ``shen``: about 1.9x on 2 cores; the small planar kernels are faster serial).
    """

    beam: Beam
    material: Material
    constraints: tuple = ()
    loads: tuple = ()
    threads: int = 1

    def __post_init__(self) -> None:
        if not isinstance(self.beam, Beam):
            raise ValueError(f"beam: expected a Beam, got {type(self.beam).__name__}")
        if not isinstance(self.material, Material):
            raise ValueError(f"material: expected a Material, got {type(self.material).__name__}")
        object.__setattr__(self, "constraints", tuple(self.constraints))
        object.__setattr__(self, "loads", tuple(self.loads))
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or self.threads < 1:
            raise ValueError(f"threads: must be a positive integer, got {self.threads!r}")
        el = self.beam.element
        if self.material.law.dim != el.dim:
            raise ValueError(
                f"law: {self.material.law.value!r} is for {self.material.law.dim}D elements; "
                f"element {el.name!r} is {el.dim}D"
            )
        check_measure(el, self.material.measure)
        dofs = self.dofs
        for c in self.constraints:
            if not isinstance(c, (Clamp, Pin, Symmetry, Prescribed, RotatingClamp)):
                raise ValueError(f"constraints: unknown constraint {c!r}")
            c.fixed_dofs(dofs)
        for load in self.loads:
            if isinstance(load, Gravity):
                load.validate(dofs)
                if self.material.density is None:
                    raise ValueError("density: gravity needs the material's density")
            elif isinstance(load, (PointForce, PointMoment)):
                load.validate(dofs)
            else:
                raise ValueError(f"loads: unknown load {load!r}")

    # ---- numbering -------------------------------------------------------------------------------
    @cached_property
    def dofs(self) -> DofMap:
        return DofMap(self.beam)

    @cached_property
    def q_ref(self) -> np.ndarray:
        return self.dofs.reference()

    @cached_property
    def u_fixed(self) -> np.ndarray:
        """Displacements of the supported coordinates (zero but where prescribed)."""
        u = np.zeros(self.dofs.n_dofs)
        for c in self.constraints:
            if isinstance(c, Prescribed):
                for i, v in c.displacements(self.dofs).items():
                    u[i] = v
        return u

    def prescribed_motion(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(displacement, velocity, acceleration) of the supported coordinates at time t (``fixed`` order)."""
        u, v, a = self.u_fixed.copy(), np.zeros(self.dofs.n_dofs), np.zeros(self.dofs.n_dofs)
        for c in self.constraints:
            if isinstance(c, RotatingClamp):
                for i, (ui, vi, ai) in c.motion(self.dofs, t).items():
                    u[i], v[i], a[i] = ui, vi, ai
        return u[self.fixed], v[self.fixed], a[self.fixed]

    @property
    def moving_supports(self) -> bool:
        return any(isinstance(c, RotatingClamp) for c in self.constraints)

    @cached_property
    def fixed(self) -> np.ndarray:
        fixed: set[int] = set()
        for c in self.constraints:
            fixed |= c.fixed_dofs(self.dofs)
        return np.array(sorted(fixed), dtype=int)

    @cached_property
    def free(self) -> np.ndarray:
        return np.setdiff1d(np.arange(self.dofs.n_dofs), self.fixed)

    @property
    def n_free(self) -> int:
        return int(self.free.size)

    @cached_property
    def free_index(self) -> np.ndarray:
        idx = -np.ones(self.dofs.n_dofs, dtype=int)
        idx[self.free] = np.arange(self.free.size)
        return idx

    @property
    def x_ref(self) -> np.ndarray:
        """The unknowns of the reference configuration (zero displacement)."""
        return np.zeros(self.n_free)

    @property
    def x_scale(self) -> np.ndarray:
        return self.dofs.scales()[self.free]

    @property
    def conservative(self) -> bool:
        return all(not isinstance(ld, PointMoment) or ld.conservative for ld in self.loads)

    @property
    def mat(self) -> list[float]:
        return self.material.params

    def full(self, x) -> np.ndarray:
        """All nodal coordinates from the free displacements ``x``."""
        q = self.q_ref + self.u_fixed
        q[self.free] += np.asarray(x, dtype=float).ravel()
        return q

    # ---- graphs ----------------------------------------------------------------------------------
    @cached_property
    def scatter(self) -> Scatter:
        return Scatter.build(self.dofs.element_dofs(), self.free_index, self.n_free)

    @cached_property
    def functions(self) -> ModelFunctions:
        beam, el = self.beam, self.beam.element
        n_el, n_e = beam.n_elements, el.n_dofs
        x = ca.MX.sym("x", self.n_free)
        lam = ca.MX.sym("lam")
        mat = ca.MX.sym("mat", 3)
        up = ca.MX.sym("up", self.fixed.size)
        P = ca.DM.triplet(
            self.free.tolist(), list(range(self.n_free)), ca.DM.ones(self.n_free), self.dofs.n_dofs, self.n_free
        )
        Pf = ca.DM.triplet(
            self.fixed.tolist(),
            list(range(self.fixed.size)),
            ca.DM.ones(self.fixed.size),
            self.dofs.n_dofs,
            self.fixed.size,
        )
        u = Pf @ up + P @ x
        q = ca.DM(self.q_ref) + u
        # elastic part: the element kernel mapped over the mesh, scattered
        kernel = element_kernel(el, self.material.law, measure=self.material.measure)
        ue = ca.reshape(u[self.dofs.element_dofs().ravel().tolist()], n_e, n_el)
        geom = ca.DM(beam.geom)

        def mapped(f: ca.Function) -> ca.Function:
            return f.map(n_el, "thread", self.threads) if self.threads > 1 else f.map(n_el)

        strain = ca.sum2(mapped(kernel.energy)(ue, geom, mat))
        _, g_e = mapped(kernel.gradient)(ue, geom, mat)
        h_e = mapped(kernel.hessian)(ue, geom, mat)
        sc = self.scatter
        grad = sc.grad @ ca.vec(g_e)
        hess = ca.MX(sc.sparsity, sc.hess @ ca.vec(h_e))
        # loads
        work: ca.MX = ca.MX(0)
        force = ca.MX.zeros(self.dofs.n_dofs)
        for load in self.loads:
            terms = (
                load.terms(self.dofs, q, self.material.density)
                if isinstance(load, Gravity)
                else load.terms(self.dofs, q)
            )
            work = work + terms.work
            if terms.force is not None:
                force = force + terms.force
        load_grad = ca.gradient(work, x) + P.T @ force
        load_jac = ca.jacobian(load_grad, x)
        residual = grad - lam * load_grad
        tangent = hess - lam * load_jac
        gen_in, gen_names = [x, up, lam, mat], ["x", "up", "lam", "mat"]
        energy_up = ca.Function("energy_up", gen_in, [strain, work], gen_names, ["U", "W"])
        residual_up = ca.Function("residual_up", gen_in, [residual], gen_names, ["R"])
        tangent_up = ca.Function("tangent_up", gen_in, [tangent], gen_names, ["K"])
        # the model's own supports: up fixed at the model's values
        x, lam, mat = ca.MX.sym("x", self.n_free), ca.MX.sym("lam"), ca.MX.sym("mat", 3)
        upv = ca.DM(self.u_fixed[self.fixed])
        U, W = energy_up(x, upv, lam, mat)
        R = residual_up(x, upv, lam, mat)
        K = tangent_up(x, upv, lam, mat)
        inputs, names = [x, lam, mat], ["x", "lam", "mat"]
        dx = -ca.solve(K, R, "csparse")
        return ModelFunctions(
            potential=ca.Function("potential", inputs, [U - lam * W], names, ["Pi"]),
            residual=ca.Function("residual", inputs, [R], names, ["R"]),
            tangent=ca.Function("tangent", inputs, [K], names, ["K"]),
            strain_energy=ca.Function("strain_energy", inputs, [U], names, ["U"]),
            newton_step=ca.Function("newton_step", inputs, [R, dx], names, ["R", "dx"]),
            energy_up=energy_up,
            residual_up=residual_up,
            tangent_up=tangent_up,
        )

    @cached_property
    def mass(self) -> ca.DM:
        """Consistent mass matrix over all coordinates (needs the density)."""
        if self.material.density is None:
            raise ValueError("density: the mass matrix needs the material's density")
        return mass_matrix(self.dofs, self.material.density)

    # ---- post-processing -------------------------------------------------------------------------
    def rotation(self, q, x: float) -> float:
        """Angle (rad) of r_X in the X–Y plane at the centreline point X, unwrapped from the root."""
        return float(section_angle(self.dofs, np.asarray(q, dtype=float), x))

    def material_point(self, q, x: float, y: float = 0.0, z: float = 0.0) -> np.ndarray:
        """Position of the material point (X, Y, Z) for nodal coordinates ``q``."""
        beam = self.beam
        e, xi = beam.locate(x)
        s = shape_values(beam.element, beam.geom, xi, y, z)[0]
        return expand(s, beam.dim) @ np.asarray(q, dtype=float)[self.dofs.element_dofs()[e]]

    def point(self, q, x: float) -> tuple[np.ndarray, np.ndarray]:
        """(position, r_X) of the centreline point X = ``x`` for nodal coordinates ``q``."""
        idx, s, s_x = point_matrix(self.dofs, x)
        qe = np.asarray(q, dtype=float)[idx]
        return s @ qe, s_x @ qe

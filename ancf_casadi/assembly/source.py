"""What the assembly reads of a model: :class:`AssemblySource`.

The assembly builds the casadi Functions of a model (:mod:`ancf_casadi.assembly.functions`) from its numbering,
its coordinate partition, its material and loads, and how to evaluate the element kernel.  It states these
needs as a structural type, so that it depends on the pieces of a model (the numbering, the mesh, the loads)
and not on the model class, which builds its Functions through the assembly.
:class:`~ancf_casadi.assembly.model.Model` satisfies it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    import numpy as np

    from ancf_casadi.assembly.scatter import Scatter
    from ancf_casadi.kernels.compiled import CompileOptions
    from ancf_casadi.kernels.materials import Material
    from ancf_casadi.kernels.preintegration import Integration
    from ancf_casadi.model.dofs import DofMap
    from ancf_casadi.model.loads import Load
    from ancf_casadi.model.mesh import Beam
    from ancf_casadi.model.structure import Structure


class AssemblySource(Protocol):
    """A model as the assembly sees it: read-only attributes, no graph."""

    @property
    def beam(self) -> Beam | Structure:
        """The meshed beam or structure (its element and its number of elements)."""

    @property
    def material(self) -> Material:
        """The material: its law and strain measure select the element kernel."""

    @property
    def loads(self) -> tuple[Load, ...]:
        """The loads, each giving its work and generalised force through the assembly context."""

    @property
    def threads(self) -> int:
        """Threads of the mapped element kernels (1: serial)."""

    @property
    def compiled(self) -> CompileOptions | None:
        """How to compile the element kernel, or None for the interpreted kernel."""

    @property
    def integration(self) -> Integration | str:
        """How the element kernel integrates."""

    @property
    def dofs(self) -> DofMap:
        """The numbering of all nodal coordinates."""

    @property
    def q_ref(self) -> np.ndarray:
        """The reference nodal coordinates (all of them)."""

    @property
    def fixed(self) -> np.ndarray:
        """The supported coordinates, ascending."""

    @property
    def free(self) -> np.ndarray:
        """The free coordinates (the unknowns ``x``), ascending."""

    @property
    def n_free(self) -> int:
        """The number of free coordinates."""

    @property
    def jointed(self) -> bool:
        """Whether joints eliminate coordinates."""

    @property
    def u_fixed(self) -> np.ndarray:
        """The supports' displacements of all coordinates at t = 0 (zero elsewhere)."""

    @property
    def parameters(self) -> tuple[str, ...]:
        """The names of the model parameters, the order of ``p``."""

    @property
    def n_params(self) -> int:
        """The number of model parameters."""

    @property
    def scatter(self) -> Scatter:
        """The scatter of the element blocks into the free coordinates."""

    def coordinate_rows(self, which: str = "free") -> list[dict[int, float]]:
        """For every coordinate, its displacement as ``{column: coefficient}`` of the free displacements x
        (``which="free"``) or of the supports' ``up`` (``"fixed"``)."""

"""A static equilibrium with its status, its convergence record and its post-processing."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ancf_casadi.diagnostics.sanity import Sanity, assess
from ancf_casadi.results.records import displacement_table, point_record
from ancf_casadi.status import Status

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


@dataclass(frozen=True)
class StaticSolution:
    """An equilibrium of ``model`` at load factor ``lam``."""

    model: Model
    x: np.ndarray
    lam: float
    status: Status
    iterations: int
    build_s: float
    solve_s: float
    load_steps: tuple[float, ...] = ()
    history: tuple[np.ndarray, ...] = field(default=(), repr=False)
    detail: str = ""
    # how the last load step was accepted: on the "residual" (below tol), or on the Newton "step" (or a
    # "stalled step") where the residual's round-off floor (``residual_floor``, scaled, about) exceeds tol
    criterion: str = ""
    residual: float = float("nan")
    residual_floor: float = float("nan")

    @property
    def q(self) -> np.ndarray:
        return self.model.full(self.x)

    @cached_property
    def sanity(self) -> Sanity:
        """Largest strain, stability and warnings (:func:`ancf_casadi.diagnostics.assess`, computed once)."""
        return assess(self)

    @property
    def warnings(self) -> tuple[str, ...]:
        return self.sanity.warnings

    @property
    def max_strain(self) -> float:
        return self.sanity.max_strain

    @property
    def stable(self) -> bool:
        return self.sanity.stable

    def point(self, x: float, member: str | None = None) -> dict:
        """Position, displacement and rotation (rad, of r_X in the X–Y plane, unwrapped from the root) at X
        (of ``member`` in a structure)."""
        return point_record(self.model, self.q, x, member)

    def tip(self, member: str | None = None) -> dict:
        """The point at the end of ``member`` (default: the beam, or the last member of a structure)."""
        member = self.model.tip_member if member is None else member
        return self.point(self.model.dofs.member(member).beam.length, member)

    def history_points(self, x: float, member: str | None = None) -> np.ndarray:
        """Displacement of the centreline point X at every recorded iteration, (n_iter, dim)."""
        return displacement_table(self.model, [self.model.full(h) for h in self.history], x, member)[0]

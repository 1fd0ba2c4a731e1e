"""The assembly context: what a load or a support sees of the model while the graphs are built.

Loads and supports contribute to the model's casadi Functions through one protocol each (see
:mod:`ancf_casadi.model.loads` and :mod:`ancf_casadi.model.constraints`); both receive this context: the numbering,
the symbolic nodal coordinates ``q``, the material, the symbolic time ``t`` and the symbolic column of
named model parameters ``p`` (ordered as ``parameters``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ancf_casadi.kernels.materials import Material
from ancf_casadi.model.dofs import DofMap


@dataclass(frozen=True)
class AssemblyContext:
    dofs: DofMap
    q: ca.MX
    material: Material
    t: ca.MX
    p: ca.MX
    parameters: tuple[str, ...] = ()

    def param(self, name: str | None) -> ca.MX | float:
        """The symbolic value of the model parameter ``name`` (1.0 for None)."""
        if name is None:
            return 1.0
        try:
            return self.p[self.parameters.index(name)]
        except ValueError:
            raise ValueError(f"param: {name!r} is not a model parameter ({', '.join(self.parameters)})") from None

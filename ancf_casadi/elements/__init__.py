"""The element registry: every element by name."""

from __future__ import annotations

from ancf_casadi.elements.cable import CABLE
from ancf_casadi.elements.cable3d import CABLE3D
from ancf_casadi.elements.cable5 import CABLE5
from ancf_casadi.elements.ne import NE
from ancf_casadi.elements.ne3d import NE3D
from ancf_casadi.elements.ne3d_eas import NE3D_EAS
from ancf_casadi.elements.ne_ans import NE_ANS
from ancf_casadi.elements.omsh import OMSH
from ancf_casadi.elements.omsh3d import OMSH3D
from ancf_casadi.elements.patsh import PATSH
from ancf_casadi.elements.shen import SHEN
from ancf_casadi.kernels.element import Element

ELEMENTS: dict[str, Element] = {
    e.name: e for e in (OMSH, PATSH, NE, SHEN, NE_ANS, CABLE, CABLE5, NE3D, OMSH3D, NE3D_EAS, CABLE3D)
}


def get_element(name: str | Element) -> Element:
    """The element called ``name`` (an :class:`Element` is returned as it is)."""
    if isinstance(name, Element):
        return name
    try:
        return ELEMENTS[name]
    except (KeyError, TypeError):
        raise ValueError(f"element: unknown element {name!r}; known: {', '.join(ELEMENTS)}") from None


__all__ = [
    "CABLE",
    "CABLE3D",
    "CABLE5",
    "ELEMENTS",
    "Element",
    "get_element",
    "NE",
    "NE3D",
    "NE3D_EAS",
    "NE_ANS",
    "OMSH",
    "OMSH3D",
    "PATSH",
    "SHEN",
]

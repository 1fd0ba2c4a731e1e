"""The element registry: every element by name."""

from __future__ import annotations

from .base import Element
from .cable import CABLE
from .cable3d import CABLE3D
from .cable5 import CABLE5
from .ne import NE
from .ne3d import NE3D
from .ne3d_eas import NE3D_EAS
from .ne_ans import NE_ANS
from .omsh import OMSH
from .omsh3d import OMSH3D
from .patsh import PATSH
from .shen import SHEN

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

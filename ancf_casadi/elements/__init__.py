"""The element registry: every element by name."""

from __future__ import annotations

from .base import Element
from .cable import CABLE
from .cable5 import CABLE5
from .ne import NE
from .ne_ans import NE_ANS
from .omsh import OMSH
from .patsh import PATSH
from .shen import SHEN

ELEMENTS: dict[str, Element] = {e.name: e for e in (OMSH, PATSH, NE, SHEN, NE_ANS, CABLE, CABLE5)}


def get_element(name: str | Element) -> Element:
    """The element called ``name`` (an :class:`Element` is returned as it is)."""
    if isinstance(name, Element):
        return name
    try:
        return ELEMENTS[name]
    except (KeyError, TypeError):
        raise ValueError(f"element: unknown element {name!r}; known: {', '.join(ELEMENTS)}") from None


__all__ = ["CABLE", "CABLE5", "ELEMENTS", "Element", "get_element", "NE", "NE_ANS", "OMSH", "PATSH", "SHEN"]

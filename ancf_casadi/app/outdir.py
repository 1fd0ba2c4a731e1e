"""Output folders: checked before any solve, so that a run never ends in an error after its work."""

from __future__ import annotations

import os
from pathlib import Path


class OutError(ValueError):
    """An output folder that cannot be written; the message starts with ``out``."""


def check_out(out: Path) -> Path:
    """Check, before any solve, that the results can be written to the folder ``out`` (created later, by
    the run): it is a folder or can become one, and the first existing folder on its way is writable."""
    if out.exists() and not out.is_dir():
        raise OutError(f"out: {str(out)!r} is a file, not a folder")
    parent = out
    while not parent.exists():
        if parent.parent == parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise OutError(f"out: {str(parent)!r} is a file, so {str(out)!r} cannot be a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutError(f"out: no permission to write in {str(parent)!r}")
    return out

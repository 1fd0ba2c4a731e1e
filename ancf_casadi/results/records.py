"""Result records: the point, displacement and summary records that static solutions, paths,
trajectories and the command line report, built on the centreline interpolation of
:mod:`ancf_casadi.model.points`."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ancf_casadi.model.points import node_positions, pad3, point, rotation

if TYPE_CHECKING:
    from ancf_casadi.assembly.model import Model


def point_record(model: Model, q, x: float, member: str | None = None) -> dict:
    """``X``, ``position``, ``displacement`` (lists of dim floats) and ``rotation`` at the point X (of
    ``member`` in a structure)."""
    dofs = model.dofs.member(member)
    (pos,), _ = point(dofs, q, [x])
    (ref,), _ = point(dofs, model.q_ref, [x])
    return {
        "X": float(x),
        "position": pos.tolist(),
        "displacement": (pos - ref).tolist(),
        "rotation": float(rotation(dofs, q, [x])[0]),
    }


def displacement_table(model: Model, qs, x: float, member: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Displacements (n, dim) and rotations (n,) of the point X (of ``member``) for each row of ``qs``."""
    dofs = model.dofs.member(member)
    (ref,), _ = point(dofs, model.q_ref, [x])
    pos = np.array([point(dofs, q, [x])[0][0] for q in qs]).reshape(-1, model.beam.dim)
    rot = np.array([rotation(dofs, q, [x])[0] for q in qs])
    return pos - ref, rot


def summary(model: Model, q, status, detail: str = "", x: float | None = None, member: str | None = None) -> dict:
    """The record the command line writes: status, message, the point X (default: the tip, the end of the
    last member of a structure) padded to three components, element, mesh and the node positions."""
    member = model.tip_member if member is None else member
    x = model.dofs.member(member).beam.length if x is None else x
    tip = point_record(model, q, x, member)
    return {
        "status": status.value,
        "message": status.message + (f"; {detail}" if detail else ""),
        "tip": {
            "X": tip["X"],
            "position": pad3(tip["position"]),
            "displacement": pad3(tip["displacement"]),
            "rotation": tip["rotation"],
        },
        "element": model.beam.element.name,
        "n_elements": model.beam.n_elements,
        "nodes": node_positions(model.dofs, q),
    } | ({} if member is None else {"member": member})


def strict_json(value, where: str = "") -> tuple[object, list[str]]:
    """``value`` with every number that is not finite (NaN, +-inf) replaced by None, so that strict JSON
    parsers read it, and the dotted keys (``model.candidates[2].estimated_error``) of what was replaced."""
    if isinstance(value, dict):
        out, replaced = {}, []
        for k, v in value.items():
            out[k], sub = strict_json(v, f"{where}.{k}" if where else str(k))
            replaced += sub
        return out, replaced
    if isinstance(value, (list, tuple)):
        items = [strict_json(v, f"{where}[{i}]") for i, v in enumerate(value)]
        return [v for v, _ in items], [key for _, sub in items for key in sub]
    if isinstance(value, np.ndarray):
        return strict_json(value.tolist(), where)
    if isinstance(value, (float, np.floating)) and not np.isfinite(value):
        return None, [where]
    if isinstance(value, np.generic):
        return value.item(), []
    return value, []

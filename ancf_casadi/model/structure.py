"""Several members in one model, joined rigidly or by hinges.

A :class:`Structure` is a tuple of named :class:`Member` s (each a :class:`~ancf_casadi.model.mesh.Beam` with its
own geometry, section and mesh; one element type per model) and :class:`Joint` s.  Its nodes are numbered
member after member, so the model's coordinates are those of the members side by side
(:class:`~ancf_casadi.model.dofs.DofMap`); a structure stands where a model takes a beam
(``Model(Structure(...), material, ...)``), and supports and loads name their member (``member="leg"``,
``at`` the arclength along it).

Joints eliminate coordinates of member ``b`` at its joined node, which become linear functions of those of
member ``a`` there (:func:`joint_map`):

* ``hinge``: the positions are equal; the rotations are free (a revolute joint in the plane, spherical in
  space).
* ``rigid``: the positions are equal and the position gradients at the centreline are carried by the same
  deformation gradient, ``[r_X, r_Y(, r_Z)]_b = [r_X, r_Y(, r_Z)]_a J0_a^-1 J0_b`` with ``J0`` the reference
  gradients there (for a corner, ``J0_a^-1 J0_b`` is the fixed relative rotation of the two section
  frames): the section turns as one.  A planar cable, with r_X only, turns its tangent by the fixed angle
  between the two reference tangents.  Coordinates of higher order (a cable5's r_XX, the second section
  gradients) stay free on both sides.

The unknowns are then the independent coordinates; ``q = q_ref + T u`` with a constant sparse ``T``
(identity rows for the independent coordinates, the joint's coefficients for the eliminated ones), so the
assembled gradient is ``T^T g`` and the tangent ``T^T K T`` (:class:`~ancf_casadi.assembly.functions.Scatter`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ancf_casadi.kernels.shapes import shape_derivative, shape_values
from ancf_casadi.model.mesh import Beam

JOINT_KINDS = ("rigid", "hinge")


@dataclass(frozen=True)
class Member:
    """A named beam of a structure."""

    name: str
    beam: Beam

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"name: a member needs a non-empty name, got {self.name!r}")
        if not isinstance(self.beam, Beam):
            raise ValueError(f"beam: member {self.name!r} needs a Beam, got {type(self.beam).__name__}")


@dataclass(frozen=True)
class Joint:
    """A joint of ``kind`` (``"rigid"`` or ``"hinge"``) between the node of member ``a`` at ``at_a`` and
    that of member ``b`` at ``at_b`` (arclengths of nodes, or ``"start"`` / ``"end"``).  The nodes must
    coincide in the reference."""

    kind: str
    a: str
    b: str
    at_a: float | str = "end"
    at_b: float | str = "start"

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise ValueError(f"kind: unknown joint kind {self.kind!r}; known: {', '.join(JOINT_KINDS)}")
        for key in ("a", "b"):
            if not isinstance(getattr(self, key), str):
                raise ValueError(f"{key}: must be a member name, got {getattr(self, key)!r}")
        if self.a == self.b:
            raise ValueError(f"b: a joint joins two different members, got {self.a!r} twice")


def _end(beam: Beam, at, what: str) -> int:
    if at == "start":
        return 0
    if at == "end":
        return beam.n_elements
    if isinstance(at, str):
        raise ValueError(f"{what}: must be 'start', 'end' or the arclength of a node, got {at!r}")
    return beam.node_at(at, what)


@dataclass(frozen=True)
class Structure:
    """Members and joints (see the module documentation); stands where a model takes a beam."""

    members: tuple[Member, ...]
    joints: tuple[Joint, ...] = ()

    def __post_init__(self) -> None:
        try:
            members = tuple(self.members)
            joints = tuple(self.joints)
        except TypeError:
            raise ValueError("members: must be a list of Member") from None
        if not members:
            raise ValueError("members: a structure needs at least one member")
        for m in members:
            if not isinstance(m, Member):
                raise ValueError(f"members: expected Member, got {type(m).__name__}")
        names = [m.name for m in members]
        for n in names:
            if names.count(n) > 1:
                raise ValueError(f"name: two members are called {n!r}")
        el = members[0].beam.element
        for m in members[1:]:
            if m.beam.element != el:
                raise ValueError(
                    f"element: member {m.name!r} uses {m.beam.element.name!r}, member {names[0]!r} {el.name!r}; "
                    "a model has one element type"
                )
        object.__setattr__(self, "members", members)
        object.__setattr__(self, "joints", joints)
        for j in joints:
            if not isinstance(j, Joint):
                raise ValueError(f"joints: expected Joint, got {type(j).__name__}")
            for key in ("a", "b"):
                if getattr(j, key) not in names:
                    raise ValueError(f"{key}: unknown member {getattr(j, key)!r}; members: {', '.join(names)}")
            na = _end(self.member(j.a).beam, j.at_a, "at_a")
            nb = _end(self.member(j.b).beam, j.at_b, "at_b")
            ra = self.member(j.a).beam.node_reference(na)[0]
            rb = self.member(j.b).beam.node_reference(nb)[0]
            gap = float(np.linalg.norm(ra - rb))
            if gap > 1e-9 * self.length:
                raise ValueError(
                    f"at_b: member {j.b!r} at {j.at_b!r} lies {gap:.3g} m from member {j.a!r} at {j.at_a!r}; "
                    "joined nodes must coincide"
                )
        _check_topology(self, joints)

    # ---- the members -------------------------------------------------------------------------------
    def member_index(self, name: str) -> int:
        for k, m in enumerate(self.members):
            if m.name == name:
                return k
        raise ValueError(f"member: unknown member {name!r}; members: {', '.join(m.name for m in self.members)}")

    def member(self, name: str) -> Member:
        return self.members[self.member_index(name)]

    @property
    def node_offsets(self) -> np.ndarray:
        """The global number of each member's first node."""
        return np.concatenate([[0], np.cumsum([m.beam.n_nodes for m in self.members])[:-1]]).astype(int)

    @property
    def element_offsets(self) -> np.ndarray:
        """The global number of each member's first element."""
        return np.concatenate([[0], np.cumsum([m.beam.n_elements for m in self.members])[:-1]]).astype(int)

    def first_nodes(self) -> np.ndarray:
        """The first node of every element, member after member."""
        return np.concatenate(
            [off + np.arange(m.beam.n_elements) for off, m in zip(self.node_offsets, self.members, strict=True)]
        )

    # ---- what a model asks of its beam -------------------------------------------------------------
    @property
    def element(self):
        return self.members[0].beam.element

    @property
    def dim(self) -> int:
        return self.element.dim

    @property
    def n_nodes(self) -> int:
        return sum(m.beam.n_nodes for m in self.members)

    @property
    def n_elements(self) -> int:
        return sum(m.beam.n_elements for m in self.members)

    @property
    def length(self) -> float:
        """The longest member's length (the scale of positions)."""
        return max(m.beam.length for m in self.members)

    @property
    def plain(self) -> bool:
        return False

    def _first(self, name: str):
        return getattr(self.members[0].beam, name)

    height = property(lambda self: self._first("height"))
    width = property(lambda self: self._first("width"))
    area = property(lambda self: self._first("area"))
    second_moment = property(lambda self: self._first("second_moment"))
    geom = property(lambda self: self._first("geom"))
    element_length = property(lambda self: self._first("element_length"))

    def reference_coordinates(self) -> np.ndarray:
        el = self.element
        q = np.zeros((self.n_nodes, el.coords_per_node, el.dim))  # a mesh beyond memory fails here, at once
        for off, m in zip(self.node_offsets, self.members, strict=True):
            q[off : off + m.beam.n_nodes] = m.beam.reference_coordinates()
        return q

    def node_at(self, x, what: str = "at") -> int:
        raise ValueError(f"member: {what} = {x!r} needs a member in a structure of {len(self.members)} members")

    locate = node_at


def _check_topology(structure: Structure, joints: tuple[Joint, ...]) -> None:
    """Refuse, naming the joint by its number, a node joined twice as ``b`` (its coordinates would be
    eliminated twice) and a joint between nodes the earlier joints already join (a loop)."""
    as_b: dict[tuple[str, int], int] = {}
    parent: dict[tuple[str, int], tuple[str, int]] = {}

    def root(x: tuple[str, int]) -> tuple[str, int]:
        while parent.get(x, x) != x:
            x = parent[x]
        return x

    for k, j in enumerate(joints):
        na = _end(structure.member(j.a).beam, j.at_a, "at_a")
        nb = _end(structure.member(j.b).beam, j.at_b, "at_b")
        a, b = (j.a, na), (j.b, nb)
        if b in as_b:
            raise ValueError(
                f"b: joint {k} joins member {j.b!r} at {j.at_b!r} as 'b', as joint {as_b[b]} does; "
                "a node is 'b' of one joint at most (make it 'a' of the other)"
            )
        if root(a) == root(b):
            raise ValueError(
                f"b: joint {k} joins member {j.a!r} at {j.at_a!r} and member {j.b!r} at {j.at_b!r}, which the "
                "earlier joints join already (a loop of joints); leave it out"
            )
        as_b[b] = k
        parent[root(b)] = root(a)


def _node_operators(dofs, node: int) -> np.ndarray:
    """Rows (position, then gradients along X, Y(, Z)) of (dim * (1 + dim), n node coordinates): the
    centreline position and gradients at the node from that node's coordinates only."""
    beam = dofs.beam
    el = beam.element
    e, xi = (node, 0.0) if node < beam.n_elements else (node - 1, 1.0)
    vals = shape_values(el, beam.geom, xi)
    half = el.coords_per_node
    cols = slice(0, half) if xi == 0.0 else slice(half, 2 * half)
    rows = [np.kron(v[cols][None, :], np.eye(el.dim)) for v in vals[: 1 + el.dim]]
    return np.vstack(rows)


def _second_operators(dofs, node: int) -> dict[tuple[int, int], np.ndarray]:
    """The second derivatives d2r / dX_i dX_j (i <= j) at the node that its own coordinates give
    (dim x n node coordinates each; those that need the other node's coordinates, or vanish, left out)."""
    beam = dofs.beam
    el = beam.element
    e, xi = (node, 0.0) if node < beam.n_elements else (node - 1, 1.0)
    half = el.coords_per_node
    own = slice(0, half) if xi == 0.0 else slice(half, 2 * half)
    other = slice(half, 2 * half) if xi == 0.0 else slice(0, half)
    out = {}
    for i in range(el.dim):
        for j in range(i, el.dim):
            order = [0, 0, 0]
            order[i] += 1
            order[j] += 1
            v = np.asarray(shape_derivative(el, tuple(order))(xi, 0.0, 0.0, beam.geom)).ravel()
            if np.abs(v[other]).max() < 1e-12 * max(1.0, np.abs(v).max()) and np.abs(v[own]).max() > 0:
                out[(i, j)] = np.kron(v[own][None, :], np.eye(el.dim))
    return out


def _second_order(da, na: int, db, nb: int, M, qa: np.ndarray, qb: np.ndarray):
    """Rows ``(Ca, Cb)`` relating b's second derivatives at the joint to a's, ``r_ij^b = sum M_ki M_lj
    r_kl^a``, for those that both sides give at the node and that the reference satisfies; None if none."""
    if M is None:
        return None
    Sa, Sb = _second_operators(da, na), _second_operators(db, nb)
    rows_a: list[np.ndarray] = []
    rows_b: list[np.ndarray] = []
    if not Sa:
        return None
    for (i, j), Ob in Sb.items():
        if i >= M.shape[1] or j >= M.shape[1]:
            continue
        Ca = np.zeros_like(Sa[next(iter(Sa))])
        ok = True
        for k in range(M.shape[0]):
            for m in range(M.shape[0]):
                c = M[k, i] * M[m, j]
                if abs(c) < 1e-12:
                    continue
                key = (min(k, m), max(k, m))
                if key not in Sa:
                    ok = False
                    break
                Ca = Ca + c * Sa[key]
            if not ok:
                break
        if ok and np.abs(Ca @ qa - Ob @ qb).max() < 1e-9:
            rows_a.append(Ca)
            rows_b.append(Ob)
    if not rows_a:
        return None
    return np.vstack(rows_a), np.vstack(rows_b)


def _rotation_2d(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The planar map taking vector ``a`` to vector ``b`` (a rotation times |b| / |a|)."""
    ang = math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])
    c, s = math.cos(ang), math.sin(ang)
    return np.array([[c, -s], [s, c]]) * (np.linalg.norm(b) / np.linalg.norm(a))


def joint_map(structure: Structure, dofs) -> tuple[np.ndarray, dict[int, dict[int, float]]]:
    """(eliminated coordinates, their rows): each eliminated global coordinate as a combination
    ``{independent coordinate: coefficient}`` (displacements and coordinates alike, since the reference
    satisfies every joint).  Raises ValueError naming ``joints`` for a joint the element cannot carry."""
    el = structure.element
    dim = el.dim
    rows: dict[int, dict[int, float]] = {}
    for j in structure.joints:
        da, db = dofs.member(j.a), dofs.member(j.b)
        na, nb = _end(da.beam, j.at_a, "at_a"), _end(db.beam, j.at_b, "at_b")
        ia, ib = np.array(da.node_dofs(na)), np.array(db.node_dofs(nb))
        qa, qb = da.beam.node_reference(na).ravel(), db.beam.node_reference(nb).ravel()
        Oa, Ob = _node_operators(da, na), _node_operators(db, nb)
        n_grad = dim if el.has_section else 1
        if j.kind == "hinge":
            Ca, Cb = Oa[:dim], Ob[:dim]
        else:
            Ga = Oa[dim : dim * (1 + n_grad)]
            Gb = Ob[dim : dim * (1 + n_grad)]
            J0a = (Ga @ qa).reshape(n_grad, dim).T  # columns r_X, r_Y(, r_Z)
            J0b = (Gb @ qb).reshape(n_grad, dim).T
            M: np.ndarray | None
            if el.has_section:
                M = np.linalg.solve(J0a, J0b)  # G_b = G_a M
                Ga_map = np.kron(M.T, np.eye(dim)) @ Ga  # vec(G_a M) = (M^T kron I) vec(G_a)
            elif dim == 2:
                turn = _rotation_2d(J0a[:, 0], J0b[:, 0])
                Ga_map = turn @ Ga
                M = np.eye(1) if np.allclose(turn, np.eye(2), rtol=0, atol=1e-12) else None
            else:
                ta, tb = J0a[:, 0], J0b[:, 0]
                if np.linalg.norm(np.cross(ta, tb)) > 1e-9 * np.linalg.norm(ta) * np.linalg.norm(tb):
                    raise ValueError(
                        f"joints: a rigid joint of {j.a!r} and {j.b!r} at an angle needs a section frame; "
                        f"element {el.name!r} has none (use a hinge, or an element with a section)"
                    )
                ratio = np.linalg.norm(tb) / np.linalg.norm(ta)
                Ga_map = Ga * ratio
                M = np.eye(1) if abs(ratio - 1) < 1e-12 and np.dot(ta, tb) > 0 else None
            Ca, Cb = np.vstack([Oa[:dim], Ga_map]), np.vstack([Ob[:dim], Gb])
            second = _second_order(da, na, db, nb, M, qa, qb)
            if second is not None:
                Ca, Cb = np.vstack([Ca, second[0]]), np.vstack([Cb, second[1]])
        # Cb u_b = Ca u_a: choose the eliminated components of b greedily (independent columns of Cb)
        dep: list[int] = []
        for k in range(Cb.shape[1]):
            if np.linalg.matrix_rank(Cb[:, dep + [k]], tol=1e-10) == len(dep) + 1:
                dep.append(k)
            if len(dep) == Cb.shape[0]:
                break
        if len(dep) < Cb.shape[0]:
            raise ValueError(f"joints: the joint of {j.a!r} and {j.b!r} is not expressible in {el.name!r}")
        ind = [k for k in range(Cb.shape[1]) if k not in dep]
        inv = np.linalg.inv(Cb[:, dep])
        A = inv @ Ca  # from a's node coordinates
        B = -inv @ Cb[:, ind]  # from b's remaining coordinates
        for r, k in enumerate(dep):
            g = int(ib[k])
            if g in rows:
                raise ValueError(f"joints: member {j.b!r} at {j.at_b!r} is joined twice as 'b'; make it 'a' of one")
            row: dict[int, float] = {}
            for src, coef in [*zip(ia, A[r], strict=True), *zip(ib[ind], B[r], strict=True)]:
                if abs(coef) > 1e-15:
                    row[int(src)] = row.get(int(src), 0.0) + float(coef)
            rows[g] = row
    # substitute eliminated coordinates that appear in other rows (chains of joints)
    for _ in range(len(rows) + 1):
        changed = False
        for g, row in rows.items():
            hit = [s for s in row if s in rows]
            for s in hit:
                coef = row.pop(s)
                for s2, c2 in rows[s].items():
                    row[s2] = row.get(s2, 0.0) + coef * c2
                changed = True
            if g in row:
                raise ValueError("joints: the joints form a loop that eliminates a coordinate by itself")
        if not changed:
            break
    return np.array(sorted(rows), dtype=int), rows

"""Scatter: index maps from the stacked element blocks of the mapped kernel to the free coordinates.

The mapped kernel returns the element gradients ``G_e`` (n_e x n_el) and Hessians ``H_e`` (n_e x n_e n_el); the
model's residual takes ``grad = sum_e P_e^T g_e`` and its tangent ``K = sum_e P_e^T H_e P_e``.  On a model without
joints every entry of ``vec(H_e)`` either lands on exactly one nonzero of ``K`` or is dropped (a supported
coordinate), so the assembly is a sum of gathers (:class:`Gather`): the nonzeros of ``K`` are
``v[i_1] + v[i_2] + ...`` with ``v = vec(H_e)``, where layer ``r`` lists, for each nonzero that receives at least
``r`` contributions, the ``r``-th in ascending order of ``v`` (a chain of elements: one layer over all nonzeros,
a second over the blocks of the shared nodes).  Summed in the order of the matrix product it replaces
(``nonzeros(K) = A_h vec(H_e)`` with a constant 0/1 matrix, the form kept for joints, whose coefficients are
not 0/1), both give the same bits.  That constant matrix stores 24 bytes per entry of ``vec(H_e)`` as data
and is copied into the work vector at every call; the gathers store 8 bytes per entry (the source
index; a run of consecutive target positions is a slice) and write into one vector of the tangent's nonzeros,
in place, element block after element block (the kernels are mapped in chunks), so the work vector holds the
tangent and one block.

The index arrays are built in element blocks in numpy (int32 where they fit) and handed to casadi in blocks:
its constructors take Python lists, and lists of 10^7 Python ints cost gigabytes.  The tangent's pattern is
casadi's product of the element incidence with its transpose (built in C++, not from lists).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import casadi as ca
import numpy as np

# entries per block when a large index array is handed to casadi (lists of Python ints in between)
_CCS_BLOCK = 1 << 18
# entries per gather in the assembly; runs of consecutive target positions are cut out if this long on average
_PIECE, _MIN_RUN = 1 << 16, 1 << 10
# elements per block when the index maps are computed (bounds numpy's temporaries)
_ELEMENT_BLOCK = 1 << 13


def _sorted_unique(a: np.ndarray) -> np.ndarray:
    """The distinct values of ``a``, ascending (a sort and a comparison of neighbours: on these index arrays
    quicker than numpy's hashed ``unique``)."""
    a = np.sort(a)
    keep = np.ones(a.size, dtype=bool)
    keep[1:] = a[1:] != a[:-1]
    return a[keep]


def _index_dtype(bound: int) -> type:
    return np.int32 if bound < np.iinfo(np.int32).max else np.int64


def _sparsity_ccs(n_rows: int, colind: np.ndarray, rows: np.ndarray) -> ca.Sparsity:
    """The sparsity with column pointers ``colind`` and row indices ``rows``, built in blocks of columns of at
    most ``_CCS_BLOCK`` nonzeros (or one column)."""
    n_cols = colind.size - 1
    blocks: list[ca.Sparsity] = []
    c0 = 0
    while c0 < n_cols or not blocks:
        c1 = int(np.searchsorted(colind, colind[c0] + _CCS_BLOCK, side="right")) - 1
        c1 = min(max(c1, c0 + 1), n_cols)
        ci = colind[c0 : c1 + 1]
        blocks.append(ca.Sparsity(n_rows, c1 - c0, (ci - ci[0]).tolist(), rows[ci[0] : ci[-1]].tolist()))
        c0 = c1
    return blocks[0] if len(blocks) == 1 else ca.horzcat(*blocks)


def index_dm(index: np.ndarray) -> ca.DM:
    """The integers ``index`` as a column DM (casadi's index argument), handed over in blocks."""
    index = np.asarray(index).ravel()
    if index.size <= _CCS_BLOCK:
        return ca.DM(index.tolist())
    return ca.vertcat(*[ca.DM(index[i : i + _CCS_BLOCK].tolist()) for i in range(0, index.size, _CCS_BLOCK)])


def sparse_dm(rows, cols, vals, n_rows: int, n_cols: int) -> ca.DM:
    """A sparse DM from triplets, summing duplicates (``DM.triplet`` keeps only one of them)."""
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    key = cols * n_rows + rows
    uniq, inv = np.unique(key, return_inverse=True)
    summed = np.bincount(inv, weights=np.asarray(vals, dtype=float), minlength=uniq.size)
    return ca.DM.triplet((uniq % n_rows).tolist(), (uniq // n_rows).tolist(), ca.DM(summed), n_rows, n_cols)


@dataclass(frozen=True, eq=False)
class Gather:
    """``target nonzeros = sum_r v[index_r]`` on the positions ``where_r`` of the target's nonzeros (``None``:
    all of them): the assembly of a source vector ``v`` (the stacked element blocks) into a sparse target."""

    shape: tuple[int, int]
    sparsity: ca.Sparsity  # the target's
    layers: tuple[tuple[np.ndarray | None, np.ndarray], ...]  # (where_r, index_r)
    n_source: int

    def __call__(self, sources: list[ca.MX]) -> ca.MX:
        """The target (sparsity :attr:`sparsity`) from the source, given as consecutive blocks ``sources``
        (the mapped kernel's outputs, chunk after chunk: their nonzeros in order are the source vector).

        Accumulated block by block into one vector of the target's nonzeros: a block's first contributions are
        assigned, its further ones added, in place; so a block's outputs are dead once its gathers have run, and
        the work vector holds the target and one block, not the whole source."""
        offsets = np.cumsum([0] + [s.nnz() for s in sources])
        if offsets[-1] != self.n_source:
            raise ValueError(f"sources: expected {self.n_source} entries in all, got {offsets[-1]}")
        out = ca.MX.zeros(self.sparsity.nnz(), 1)
        parts = []
        for r, (where, index) in enumerate(self.layers):
            block = np.searchsorted(offsets, index, side="right") - 1
            order = np.argsort(block, kind="stable")
            pos = order if where is None else where[order]
            bounds = np.searchsorted(block[order], np.arange(len(sources) + 1))
            parts.append((r, pos, index[order] - offsets[block[order]], bounds))
        for j, src in enumerate(sources):
            for r, pos, local, bounds in parts:
                for a, b in _pieces(pos, bounds[j], bounds[j + 1]):
                    p, v = index_dm(pos[a:b]), src.nz[index_dm(local[a:b])]
                    out.nz[p] = v if r == 0 else out.nz[p] + v
        return ca.MX(self.sparsity, out)

    def matrix(self) -> ca.DM:
        """The same map as a 0/1 matrix ``A`` with ``target nonzeros = A v`` (for checks on small meshes)."""
        nnz = self.sparsity.nnz()
        r = [np.arange(nnz) if where is None else where for where, _ in self.layers]
        c = [index for _, index in self.layers]
        if not r:
            return ca.DM(nnz, self.n_source)
        rows, cols = np.concatenate(r), np.concatenate(c)
        return sparse_dm(rows, cols, np.ones(rows.size), nnz, self.n_source)

    @classmethod
    def from_pairs(
        cls,
        shape: tuple[int, int],
        keys: np.ndarray,
        pairs: Iterator[tuple[np.ndarray, np.ndarray]],
        n_source: int,
        sparsity: ca.Sparsity | None = None,
    ) -> Gather:
        """The gather onto the nonzeros ``keys`` (sorted ``col * shape[0] + row``) of the contributions ``pairs``:
        blocks ``(position in keys, source index)``, the source indices ascending from block to block.
        ``sparsity``: the pattern of ``keys`` where it is known already."""
        m = keys.size
        dtype = _index_dtype(max(n_source, m))
        count = np.zeros(m, dtype=np.int32)
        layers: list[np.ndarray] = []
        for pos, src in pairs:
            if pos.size == 0:
                continue
            order = np.lexsort((src, pos))  # by position, then source: ascending contributions per nonzero
            pos, src = pos[order], src[order]
            first = np.ones(pos.size, dtype=bool)
            first[1:] = pos[1:] != pos[:-1]
            starts = np.flatnonzero(first)
            run = np.repeat(starts, np.diff(np.append(starts, pos.size)))
            layer = count[pos] + (np.arange(pos.size) - run)
            for r in range(int(layer.max()) + 1):
                while len(layers) <= r:
                    layers.append(np.full(m, -1, dtype=dtype))
                sel = layer == r
                layers[r][pos[sel]] = src[sel]
            count[pos[starts]] += np.diff(np.append(starts, pos.size)).astype(np.int32)
        out: list[tuple[np.ndarray | None, np.ndarray]] = []
        for lay in layers:
            where = np.flatnonzero(lay >= 0)
            out.append((None, lay) if where.size == m else (where.astype(dtype), lay[where]))
        if sparsity is None:
            colind = np.searchsorted(keys // shape[0], np.arange(shape[1] + 1))
            sparsity = _sparsity_ccs(shape[0], colind, keys % shape[0])
        return cls(shape, sparsity, tuple(out), n_source)


def _pieces(pos: np.ndarray, start: int, stop: int) -> list[tuple[int, int]]:
    """``[start, stop)`` cut into pieces of at most ``_PIECE`` entries, of one size where possible (casadi reuses a
    dead work slot only for a value of the same size), and at the ends of runs of consecutive positions if these
    are long: a run's positions are a slice, which casadi stores as three integers instead of one per entry."""
    breaks = start + 1 + np.flatnonzero(np.diff(pos[start:stop]) != 1)
    runs = np.concatenate([[start], breaks, [stop]]) if breaks.size * _MIN_RUN <= stop - start else [start, stop]
    return [(a, min(a + _PIECE, b)) for a, b in zip(runs[:-1], runs[1:], strict=True) for a in range(a, b, _PIECE)]


def _incidence_pattern(loc: np.ndarray, n_free: int) -> ca.Sparsity:
    """The tangent's pattern as casadi's product ``B B^T`` of the element incidence ``B`` (free coordinate x
    element): the union of the element blocks, computed in C++ (built from Python lists, a pattern of 10^7
    nonzeros costs several times its size on the way)."""
    cols = np.sort(loc, axis=1)
    counts = np.sum(cols >= 0, axis=1)
    colind = np.concatenate([[0], np.cumsum(counts)])
    incidence = _sparsity_ccs(n_free, colind, cols[cols >= 0])
    return ca.mtimes(incidence, incidence.T)


def _hessian_blocks(loc: np.ndarray, n_free: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Blocks of elements: (key ``col * n_free + row``, index into vec(H_e)) of their entries of free pairs."""
    n_el, n_e = loc.shape
    a = np.tile(np.arange(n_e), n_e)  # column-major vec of one element Hessian: entry k is (a, b)
    b = np.repeat(np.arange(n_e), n_e)
    for e0 in range(0, n_el, _ELEMENT_BLOCK):
        blk = loc[e0 : e0 + _ELEMENT_BLOCK]
        rows, cols = blk[:, a], blk[:, b]  # (n_blk, n_e^2)
        ok = (rows >= 0) & (cols >= 0)
        e, k = np.nonzero(ok)
        yield cols[e, k].astype(np.int64) * n_free + rows[e, k], (e0 + e) * n_e * n_e + k


def _whole(sources: list[ca.MX]) -> ca.MX:
    return ca.vec(sources[0]) if len(sources) == 1 else ca.vertcat(*[ca.vec(s) for s in sources])


@dataclass(frozen=True, eq=False)
class Scatter:
    """Index maps from element blocks to the free coordinates: :meth:`gradient` and :meth:`tangent` assemble
    ``vec(G_e)`` and ``vec(H_e)`` (gathers, or matrices with joints' coefficients)."""

    sparsity: ca.Sparsity  # of the tangent
    grad_map: Gather | ca.DM  # (n_free, n_el * n_e) as a matrix
    hess_map: Gather | ca.DM  # (nnz, n_el * n_e * n_e) as a matrix

    def gradient(self, g: list[ca.MX]) -> ca.MX:
        """The assembled gradient (n_free x 1) from the element gradients, in blocks of elements ``g``."""
        return self.grad_map(g) if isinstance(self.grad_map, Gather) else self.grad_map @ _whole(g)

    def tangent(self, h: list[ca.MX]) -> ca.MX:
        """The assembled tangent (:attr:`sparsity`) from the element Hessians, in blocks of elements ``h``."""
        m = self.hess_map
        return m(h) if isinstance(m, Gather) else ca.MX(self.sparsity, m @ _whole(h))

    @property
    def grad(self) -> ca.DM:
        """The gradient's map as a 0/1 (or coefficient) matrix."""
        return self.grad_map.matrix() if isinstance(self.grad_map, Gather) else self.grad_map

    @property
    def hess(self) -> ca.DM:
        """The tangent's map as a matrix onto its nonzeros."""
        return self.hess_map.matrix() if isinstance(self.hess_map, Gather) else self.hess_map

    @classmethod
    def build(cls, elem_dofs: np.ndarray, free_index: np.ndarray, n_free: int) -> Scatter:
        n_el, n_e = elem_dofs.shape
        loc = free_index[elem_dofs]  # (n_el, n_e), -1 where fixed
        e_idx, a_idx = np.nonzero(loc >= 0)
        g_pos, g_src = loc[e_idx, a_idx], e_idx * n_e + a_idx
        grad = Gather.from_pairs((n_free, 1), np.arange(n_free), iter([(g_pos, g_src)]), n_el * n_e)
        # the tangent's pattern: the union of the blocks' keys, then each entry's position in it
        blocks = [_sorted_unique(k) for k, _ in _hessian_blocks(loc, n_free)]
        keys = _sorted_unique(np.concatenate(blocks)) if blocks else np.zeros(0, dtype=np.int64)
        del blocks
        pairs = ((np.searchsorted(keys, k), s) for k, s in _hessian_blocks(loc, n_free))
        hess = Gather.from_pairs((n_free, n_free), keys, pairs, n_el * n_e * n_e, _incidence_pattern(loc, n_free))
        if hess.sparsity.nnz() != keys.size:  # cannot happen: the product's pattern is the union of the blocks
            raise RuntimeError(f"tangent pattern of {hess.sparsity.nnz()} nonzeros for {keys.size} distinct entries")
        return cls(hess.sparsity, grad, hess)

    @classmethod
    def from_map(cls, elem_dofs: np.ndarray, rows: list[dict[int, float]], n_free: int) -> Scatter:
        """The scatter through a linear map with coefficients: global coordinate ``g`` moves by
        ``sum_j rows[g][j] x_j``, so ``grad = T^T g_e`` and ``K = T^T H_e T`` (joints)."""
        n_el, n_e = elem_dofs.shape
        g_rows, g_cols, g_vals = [], [], []
        h_i, h_j, h_flat, h_vals = [], [], [], []
        for e in range(n_el):
            slot, col, coef = [], [], []
            for a, g in enumerate(elem_dofs[e]):
                for j, c in rows[int(g)].items():
                    slot.append(a)
                    col.append(j)
                    coef.append(c)
            slot_a, col_a, coef_a = np.array(slot, dtype=np.int64), np.array(col, dtype=np.int64), np.array(coef)
            g_rows.append(col_a)
            g_cols.append(e * n_e + slot_a)
            g_vals.append(coef_a)
            # pairs (p, q): K[col_p, col_q] += coef_p coef_q H_e[slot_p, slot_q]
            h_i.append(np.repeat(col_a, col_a.size))
            h_j.append(np.tile(col_a, col_a.size))
            h_flat.append(e * n_e * n_e + np.tile(slot_a, slot_a.size) * n_e + np.repeat(slot_a, slot_a.size))
            h_vals.append(np.outer(coef_a, coef_a).ravel())
        grad = sparse_dm(np.concatenate(g_rows), np.concatenate(g_cols), np.concatenate(g_vals), n_free, n_el * n_e)
        rows_k, cols_k = np.concatenate(h_i), np.concatenate(h_j)
        key = cols_k * n_free + rows_k
        uniq, nz = np.unique(key, return_inverse=True)
        u_cols, u_rows = uniq // n_free, uniq % n_free
        colind = np.searchsorted(u_cols, np.arange(n_free + 1))
        sparsity = ca.Sparsity(n_free, n_free, colind.tolist(), u_rows.tolist())
        hess = sparse_dm(nz, np.concatenate(h_flat), np.concatenate(h_vals), len(uniq), n_el * n_e * n_e)
        return cls(sparsity, grad, hess)

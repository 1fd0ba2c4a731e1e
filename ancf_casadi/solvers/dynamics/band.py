"""A block-tridiagonal LDL^T (block Thomas algorithm) for the step Jacobian of a chain of elements, as
casadi Functions whose code does not grow with the mesh.

A beam meshed along its length has a banded step Jacobian (bandwidth 7 for the cable: two nodes of four
coordinates per element).  Cut into blocks of ``b`` coordinates (after ``offset`` padding rows, so that the
blocks fall on the nodes), it is block tridiagonal: diagonal blocks A_i, upper blocks U_i.  For a symmetric
definite matrix (the step Jacobian M / (beta h^2) + K of a conservative system at a step the integrator
resolves) the recursion

    S_0 = A_0,  S_i = A_i - U_{i-1}^T S_{i-1}^{-1} U_{i-1}

needs no pivoting (Schur complements of a definite matrix are definite), and the factors
F = (S_i^{-1}, L_i = U_{i-1}^T S_{i-1}^{-1}) are kept as data: a solve is a forward and a backward sweep of
b x b matrix-vector products.  Both the factorisation and the sweeps are one small Function applied along
the chain by :meth:`casadi.Function.mapaccum`, so the generated code and its compile are independent of the
number of elements, and the work is linear in it (about 3 b^2 flops per coordinate to factor, 4 b to solve).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

BLOCK_MAX = 16  # the largest block worth it (beyond, the general sparse LDL^T of casadi)


@dataclass(frozen=True)
class Blocks:
    """The cut of an n x n sparsity into ``count`` blocks of ``size`` after ``offset`` padding rows."""

    n: int
    size: int
    offset: int

    @property
    def count(self) -> int:
        return -(-(self.n + self.offset) // self.size)

    @property
    def padded(self) -> int:
        return self.count * self.size


def find_blocks(sp: ca.Sparsity, block_max: int = BLOCK_MAX) -> Blocks | None:
    """The smallest block size (and its offset) that makes ``sp`` block tridiagonal; None where no block of
    at most ``block_max`` does (a mesh that is not a chain, or numbered across)."""
    n = sp.size1()
    rows, cols = (np.asarray(v) for v in sp.get_triplet())
    if n < 2 or rows.size == 0:
        return None
    width = int(np.abs(rows - cols).max())
    for size in range(max(1, (width + 1) // 2), min(block_max, max(width, 1)) + 1):
        for offset in range(size):
            if np.abs((rows + offset) // size - (cols + offset) // size).max() <= 1:
                return Blocks(n, size, offset)
    return None


def _block_indices(sp: ca.Sparsity, blocks: Blocks) -> tuple[np.ndarray, np.ndarray]:
    """Indices into [J.nz, 0, 1] of the diagonal blocks (padding rows get 1 on their diagonal) and of the
    upper blocks U_{i-1} ahead of each diagonal block (zero ahead of the first), column-major, b x (b N)."""
    b, N, o, n = blocks.size, blocks.count, blocks.offset, blocks.n
    zero, one = sp.nnz(), sp.nnz() + 1
    where = {(r, c): k for k, (r, c) in enumerate(zip(*sp.get_triplet(), strict=True))}
    diag = np.full((b, b * N), zero, dtype=np.int64)
    upper = np.full((b, b * N), zero, dtype=np.int64)
    for i in range(N):
        for c in range(b):
            for r in range(b):
                gr, gc = i * b + r - o, i * b + c - o  # row and column in J (negative or >= n: padding)
                if 0 <= gr < n and 0 <= gc < n:
                    diag[r, i * b + c] = where.get((gr, gc), zero)
                elif gr == gc:
                    diag[r, i * b + c] = one
                if i > 0:  # U_{i-1}: rows of block i-1, columns of block i
                    pr = gr - b
                    if 0 <= pr < n and 0 <= gc < n:
                        upper[r, i * b + c] = where.get((pr, gc), zero)
    return diag, upper


def _reversed(X: ca.MX, chunk: int, count: int) -> ca.MX:
    """X (column-major, ``count`` contiguous chunks of ``chunk`` values) with its chunks in reverse order:
    one permutation of the nonzeros, whatever the count."""
    perm = (np.arange(count)[::-1, None] * chunk + np.arange(chunk)[None, :]).ravel().tolist()
    return ca.reshape(ca.vec(X)[perm], X.size1(), X.size2())


def band_functions(sp: ca.Sparsity, blocks: Blocks) -> tuple[ca.Function, ca.Function, int]:
    """(factor: J -> F, solve: (F, r) -> J^-1 r, size of F) for the symmetric block-tridiagonal ``sp``."""
    b, N, o, n = blocks.size, blocks.count, blocks.offset, blocks.n
    diag_idx, upper_idx = _block_indices(sp, blocks)
    S = ca.SX.sym
    # one block of the factorisation: (S_{i-1}^{-1}, A_i, U_{i-1}) -> (S_i^{-1}, L_i)
    Dp, A, Up = S("Dp", b, b), S("A", b, b), S("Up", b, b)
    L = Up.T @ Dp
    Si = A - L @ Up
    D = ca.solve(0.5 * (Si + Si.T), ca.SX.eye(b))
    step = ca.Function("band_factor_block", [Dp, A, Up], [D, L])
    # forward sweep y_i = r_i - L_i y_{i-1}; backward x_i = D_i y_i - L_{i+1}^T x_{i+1}
    yp, r, Li = S("yp", b), S("r", b), S("L", b, b)
    fwd = ca.Function("band_forward_block", [yp, r, Li], [r - Li @ yp])
    xn, y, Di, Ln = S("xn", b), S("y", b), S("D", b, b), S("Ln", b, b)
    bwd = ca.Function("band_backward_block", [xn, y, Di, Ln], [Di @ y - Ln.T @ xn])

    J = ca.MX.sym("J", sp)
    ext = ca.vertcat(J.nz[:], ca.MX(0.0), ca.MX(1.0))
    Ablk = ca.reshape(ext[diag_idx.ravel(order="F").tolist()], b, b * N)
    Ublk = ca.reshape(ext[upper_idx.ravel(order="F").tolist()], b, b * N)
    Dall, Lall = step.mapaccum("band_factor_chain", N)(ca.MX.zeros(b, b), Ablk, Ublk)
    factor = ca.Function("band_factor", [J], [ca.vertcat(ca.vec(Dall), ca.vec(Lall))], ["J"], ["F"])

    nF = 2 * b * b * N
    F, rhs = ca.MX.sym("F", nF), ca.MX.sym("r", n)
    Dall = ca.reshape(F[: b * b * N], b, b * N)
    Lall = ca.reshape(F[b * b * N :], b, b * N)
    pad = blocks.padded - n - o
    rp = ca.vertcat(*([ca.MX.zeros(o)] if o else []), rhs, *([ca.MX.zeros(pad)] if pad else []))
    Y = fwd.mapaccum("band_forward_chain", N)(ca.MX.zeros(b), ca.reshape(rp, b, N), Lall)
    Lnext = ca.horzcat(Lall[:, b:], ca.MX.zeros(b, b))  # L_{i+1} beside block i, zero beside the last
    bb = b * b
    Xr = bwd.mapaccum("band_backward_chain", N)(
        ca.MX.zeros(b), _reversed(Y, b, N), _reversed(Dall, bb, N), _reversed(Lnext, bb, N)
    )
    X = _reversed(Xr, b, N)
    x = ca.vec(X)[o : o + n]
    solve = ca.Function("band_solve", [F, rhs], [x], ["F", "b"], ["x"])
    return factor, solve, nF

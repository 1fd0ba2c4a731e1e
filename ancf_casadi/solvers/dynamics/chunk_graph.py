"""The graph of a chunk: ``K`` steps of the alpha family, each with its bounded Newton loop, in one Function.

Each step solves its residual by Newton with the factorisation of the Jacobian as data: a sparse LDL^T of the
(symmetric) step Jacobian, built symbolically on its sparsity (:func:`casadi.ldl` on SX, fill-reducing
ordering) for small systems, and for long chains of elements the block-tridiagonal LDL^T of :mod:`.band`
(code independent of the size), so that the factors can be kept across iterations and steps (modified
Newton) and the solve is a pair of sweeps.  The Newton loop is unrolled ``max_iter`` times as nested
short-circuits (:meth:`casadi.Function.if_else`): a converged step jumps over the rest of its loop at run
time.  Its start is the predictor x + h v + h^2 a / 2 + h^3 j / 6, restarted from x + h v where the first
increment says the extrapolation misleads Newton (:func:`.base.safe_start`).  The refactorisation rule is
:class:`~.base.Newton`'s: full Newton refactors at every iterate; modified Newton keeps the factors across
iterations and steps while the increments contract by ``contraction`` per iteration and the step size stays
the same.

The chunk returns every step's state, the factors at its end, and per step the iterations, the
factorisations and a convergence flag: the caller (:mod:`.chunked`) accepts the converged steps and hands a
step that did not converge to the per-step loop.  The supports must not move (their displacement is an
input, constant over the chunk) and the loads must be conservative (a symmetric Jacobian).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ancf_casadi.kernels.compiled import INTERPRETED, CompileOptions, compile_function
from ancf_casadi.solvers.dynamics.band import band_functions, find_blocks
from ancf_casadi.solvers.dynamics.base import SAFE_STEPS, NumericFunction
from ancf_casadi.solvers.dynamics.protocols import alpha_scheme

if TYPE_CHECKING:
    from ancf_casadi.solvers.dynamics.protocols import RunSystem

SX_FACTOR_MAX = 600  # unknowns up to which the LDL^T factors are generated as straight-line code
NZ = 5  # blocks of the state in a chunk: x, v, a, f and the acceleration before (and the step before)
NZ_TAIL = 2  # scalars after them: the step before and the steps left to start at x + h v
# the inputs of a chunk Function, in order
CHUNK_INPUTS = ("z0", "F0", "valid", "hF", "t0", "hs", "coef", "up", "mat", "p", "tol", "full", "renew", "contraction")


@dataclass(frozen=True)
class ChunkFunctions:
    """The chunk Function of one system, its sizes, and how it came about (``path``, ``compile_s``)."""

    function: ca.Function
    steps: int  # K, the steps of one call
    n: int  # free coordinates
    n_factor: int  # size of the packed factors (D and the nonzeros of L^T)
    max_iter: int
    path: str
    compile_s: float
    reason: str = ""

    @cached_property
    def numeric(self) -> NumericFunction:
        """The chunk Function on preallocated buffers (built once: every run of the system reuses them)."""
        return NumericFunction(self.function)


def unsupported(system: RunSystem) -> str:
    """Why a chunk cannot run ``system`` ("" when it can): its integrator must declare ``chunkable``."""
    if not system.integrator.chunkable:
        return f"integrator {system.integrator.name!r} is not chunkable (not of the alpha family)"
    if system.model.moving_supports:
        return "the supports move"
    if not system.model.conservative:
        return "a load is not conservative (the step Jacobian is not symmetric)"
    return ""


def _factor_functions(sp: ca.Sparsity) -> tuple[ca.Function, ca.Function, int]:
    """(factor: J -> F, solve: (F, b) -> J^-1 b, size of F) for the symmetric sparsity ``sp``: up to
    :data:`SX_FACTOR_MAX` unknowns the LDL^T factors on SX (straight-line code, kept across iterations);
    beyond, where the Jacobian is block tridiagonal (a chain of elements, :mod:`.band`), its block LDL^T
    factors (kept likewise, the code independent of the size); otherwise F is the Jacobian itself and each
    solve factorises it with casadi's sparse LDL^T."""
    n = sp.size1()
    if n > SX_FACTOR_MAX:
        blocks = find_blocks(sp)
        if blocks is not None:
            return band_functions(sp, blocks)
        Jx, bx = ca.MX.sym("J", sp), ca.MX.sym("b", n)
        Fx = ca.MX.sym("F", sp.nnz())
        factor = ca.Function("chunk_ldl_factor", [Jx], [Jx.nz[:]], ["J"], ["F"])
        solve = ca.Function("chunk_ldl_solve", [Fx, bx], [ca.solve(ca.MX(sp, Fx), bx, "ldl")], ["F", "b"], ["x"])
        return factor, solve, sp.nnz()
    J = ca.SX.sym("J", sp)
    D, LT, perm = ca.ldl(J, True)
    lt_sp = LT.sparsity()
    packed = ca.vertcat(D, LT.nz[:]) if LT.nnz() else D
    factor = ca.Function("chunk_ldl_factor", [J], [packed], ["J"], ["F"])
    F = ca.SX.sym("F", packed.numel())
    b = ca.SX.sym("b", n)
    LTs = ca.SX(lt_sp, F[n:]) if LT.nnz() else ca.SX(n, n)
    solve = ca.Function("chunk_ldl_solve", [F, b], [ca.ldl_solve(b, F[:n], LTs, perm)], ["F", "b"], ["x"])
    return factor, solve, int(packed.numel())


def _newton_loop(max_iter: int, n: int, nf: int, nF: int, n_params: int, it_fun, fac_sw) -> ca.Function:
    """The Newton loop of a step, ``max_iter`` iterations unrolled: iteration i and the rest are one
    short-circuit, so that a converged step jumps over the rest of its loop at once (a skip per unused
    iteration copied x and the factors 25 times a step: a fifth of the time at 1000 elements).  Inputs: go on
    (1/0), the loop state (x, F, factorisations, fresh, last |dx|, converged, failed, iterations,
    restarted), then the step's data (as ``it_fun``'s), tol, full, renew, contraction, the restart point
    and its distance."""
    S = ca.MX.sym
    st = [S("x", n), S("F", nF), S("facs"), S("fresh"), S("last"), S("conv"), S("bad"), S("its"), S("back")]
    args = [S("xa", n), S("va", n), S("aa", n), S("fa", n), S("h"), S("cf", 4), S("up1", nf), S("mat", 3)]
    args += [S("tt"), S("p", n_params)]
    tol, full, renew, contraction = S("tol"), S("full"), S("renew"), S("contraction")
    safe, jump = S("safe", n), S("jump")
    ins = [*st, *args, tol, full, renew, contraction, safe, jump]
    nxt: ca.Function | None = None
    for i in reversed(range(max_iter)):
        xk, Fk, facs, fresh, last, conv, bad, its, back = st
        xn, size = it_fun(xk, Fk, *args)
        its = its + 1
        active = ca.MX(1.0)
        if i == 0:
            # the first increment not below the extrapolated part of the predictor: restart from x + h v
            # (refactored there where the Jacobian is the step's own), this iteration spent
            back = (jump > 0) * (1 - (size < jump))
            xn = ca.if_else(back, safe, xn)
            redo = back * ca.fmax(full, renew)
            Fk = fac_sw(redo, xn, Fk, *args)
            facs = facs + redo
            fresh = ca.fmax(fresh * (1 - back), redo)
            size = ca.if_else(back, ca.inf, size)  # no verdict on this iteration (and no contraction measured)
            active = 1 - back
        finite = size < ca.inf
        # converged: the increment below tol, or (with a Jacobian of this step; Hairer & Wanner IV.8) the
        # error bound of a linearly contracting iteration, theta / (1 - theta) |dx|, theta = |dx| / |dx before|
        theta = size / last
        bound = ca.if_else(ca.logic_and(last < ca.inf, theta < 1), size * theta / ca.fmax(1 - theta, 1e-300), ca.inf)
        now = active * finite * ca.fmax(size < tol, renew * (bound < tol))
        bad = bad + active * (1 - finite)
        conv = conv + now
        going = active * (1 - now) * finite
        # modified Newton (renew = 0) refreshes as the per-step loop does, never twice in a row; with a
        # Jacobian per step (renew = 1) every slow iteration refreshes: Newton until it contracts fast
        refresh = going * ca.fmax(full, (size > contraction * last) * ca.fmax(renew, 1 - fresh))
        Fk = fac_sw(refresh, xn, Fk, *args)
        last = ca.if_else(refresh * (1 - renew), ca.inf, size)
        new = [xn, Fk, facs + refresh, refresh, last, conv, bad, its, back]
        if nxt is not None:
            new = list(nxt.call([(1 - conv) * (1 - bad), *new, *ins[len(st) :]]))
        go = ca.Function(f"chunk_newton_{i}", ins, new)
        stop = ca.Function(f"chunk_newton_{i}_done", ins, st)
        nxt = ca.Function.if_else(f"chunk_newton_{i}_if", go, stop)
    assert nxt is not None
    return nxt


def chunk_graph(system: RunSystem, steps: int, max_iter: int) -> tuple[ca.Function, int]:
    """The (interpreted) chunk Function of ``system``: ``steps`` steps, ``max_iter`` Newton iterations at most."""
    n, nf = system.n, system.n_fixed
    scheme = alpha_scheme(system, "a chunk")
    inputs, _, res, jac = scheme.graph()
    x1, x0, v0, a0, f0, h, cf, up1, ap1, ap0, mat, t1, p = inputs
    jac_sp = jac.sparsity() + jac.sparsity().T
    resF = ca.Function("chunk_residual", inputs, [res])
    jacF = ca.Function("chunk_jacobian", inputs, [ca.project(jac, jac_sp)])
    factor, solve, nF = _factor_functions(jac_sp)
    scale_inv = ca.DM(1.0 / np.asarray(system.scale, dtype=float))
    zf = ca.DM.zeros(nf)

    # one Newton iteration and one refactorisation, with their short-circuit skips
    S = ca.MX.sym
    x, F = S("x", n), S("F", nF)
    pars = [x0, v0, a0, f0, h, cf, up1, mat, t1, p]

    def call(fn, xx):
        return fn(xx, x0, v0, a0, f0, h, cf, up1, zf, zf, mat, t1, p)

    dx = -solve(F, call(resF, x))
    it_in = [x, F, *pars]
    it_fun = ca.Function("chunk_iter", it_in, [x + dx, ca.mmax(ca.fabs(dx) * scale_inv)])
    fac_fun = ca.Function("chunk_refactor", it_in, [factor(call(jacF, x))])
    fac_skip = ca.Function("chunk_refactor_skip", it_in, [F])
    fac_sw = ca.Function.if_else("chunk_refactor_if", fac_fun, fac_skip)

    # one step: (z, F, valid, hF) at t0 -> the same at t0 + h, and (iterations, factorisations, converged)
    z, valid, hF, t0 = S("z", NZ * n + NZ_TAIL), S("valid"), S("hF"), S("t0")
    tol, full, renew, contraction = S("tol"), S("full"), S("renew"), S("contraction")
    xa, va, aa, fa, ap, hp, mode = ca.vertsplit(z, [0, n, 2 * n, 3 * n, 4 * n, 5 * n, 5 * n + 1, 5 * n + 2])
    tt = t0 + h
    args = [xa, va, aa, fa, h, cf, up1, mat, tt, p]
    # predictor: Taylor to the third order, the jerk from the last two accelerations (none at the start)
    jerk = ca.if_else(hp > 0, (aa - ap) / ca.fmax(hp, 1e-300), ca.MX.zeros(n))
    safe = xa + h * va  # the restart where the extrapolation misleads Newton (base.safe_start)
    # after a restart the next SAFE_STEPS steps start at x + h v: the stiff content of the accelerations that
    # misled Newton stays a while (on a fine mesh, for good), and each restart costs an iteration and a
    # Jacobian; then the extrapolation is tried again (it saves iterations where it works)
    extrapolate = mode < 0.5
    xk = safe + extrapolate * (0.5 * h**2 * aa + h**3 / 6 * jerk)
    jump = extrapolate * ca.mmax(ca.fabs(xk - safe) * scale_inv)
    need = ca.fmax(ca.fmax(full, renew), ca.fmax(1 - valid, h != hF))
    Fk = fac_sw(need, xk, F, *args)
    ctx = [*args, tol, full, renew, contraction, safe, jump]
    loop = _newton_loop(max_iter, n, nf, nF, system.n_params, it_fun, fac_sw)
    xk, Fk, facs, _, _, conv, _, its, back = loop(1.0, xk, Fk, need, need, ca.inf, 0.0, 0.0, 0.0, 0.0, *ctx)
    a1, v1 = scheme.update(xk, xa, va, aa, h, cf)
    # R(x1) from the step's equation (its residual at x1 is below the Newton tolerance): no evaluation
    am, af = cf[0], cf[1]
    inertia = ca.MX(system.M_ff) @ ((1 - am) * a1 + am * aa) + af * fa
    if system.C is not None:
        inertia += ca.MX(system.C) @ ((1 - af) * v1 + af * va)
    f1 = -inertia / (1 - af)
    mode_next = ca.if_else(back, SAFE_STEPS, ca.fmax(mode - 1, 0))
    step_in = [z, F, valid, hF, t0, h, cf, up1, mat, p, tol, full, renew, contraction]
    step = ca.Function(
        "chunk_step",
        step_in,
        [ca.vertcat(xk, v1, a1, f1, aa, h, mode_next), Fk, conv, h, tt, ca.vertcat(its, facs, conv)],
    )
    # a step of size 0 (the unused end of the last chunk of a run) passes its input through, at no cost
    skip = ca.Function("chunk_step_skip", step_in, [z, F, valid, hF, t0, ca.MX.zeros(3)])
    step_sw = ca.Function.if_else("chunk_step_if", step, skip)

    # K steps chained
    Z0, F0, V0, HF0, T0 = S("z0", NZ * n + NZ_TAIL), S("F0", nF), S("valid"), S("hF"), S("t0")
    hs = S("hs", 1, steps)
    consts = [
        S("coef", 4),
        S("up", nf),
        S("mat", 3),
        S("p", system.n_params),
        S("tol"),
        S("full"),
        S("renew"),
        S("contraction"),
    ]
    zc, Fc, vc, hc, tc = Z0, F0, V0, HF0, T0
    Zs, infos = [], []
    for k in range(steps):
        zc, Fc, vc, hc, tc, info = step_sw(hs[k] > 0, zc, Fc, vc, hc, tc, hs[k], *consts)
        Zs.append(zc)
        infos.append(info)
    chunk = ca.Function(
        f"chunk_{steps}",
        [Z0, F0, V0, HF0, T0, hs, *consts],
        [ca.horzcat(*Zs), Fc, vc, hc, ca.horzcat(*infos)],
        list(CHUNK_INPUTS),
        ["Z", "F_end", "valid_end", "hF_end", "info"],
    )
    return chunk, nF


def build_chunk(system: RunSystem, steps: int, max_iter: int, options: CompileOptions | None) -> ChunkFunctions:
    """The chunk Function of ``system``, compiled with ``options`` (interpreted without, or where that fails)."""
    why = unsupported(system)
    if why:
        raise ValueError(f"system: a chunk cannot run it: {why}")
    fn, nF = chunk_graph(system, steps, max_iter)
    path, compile_s, reason = INTERPRETED, 0.0, "not compiled"
    if options is not None:
        c = compile_function(fn, options)
        fn, path, compile_s, reason = c.function, c.path, c.compile_s, c.reason
    return ChunkFunctions(fn, steps, system.n, nF, max_iter, path, compile_s, reason)

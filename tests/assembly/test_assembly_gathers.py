"""The assembly by gathers (:mod:`ancf_casadi.assembly.scatter`) against the products with constant 0/1 matrices it
replaces, the model's Functions independent of the chunk sizes, and a 10^4-element `ne` cantilever solved
through it."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from models import slender_cantilever as cantilever

import ancf_casadi as ac
from ancf_casadi.assembly import functions as assembly
from ancf_casadi.assembly import scatter
from ancf_casadi.model.geometry import Straight
from ancf_casadi.model.structure import Joint, Structure

H = W = 0.01


def jointed(element: str = "ne") -> ac.Model:
    mat = ac.plane_stress(E=2e11, nu=0.3, shear_factor=ac.paper_shear_factor(0.3))
    a = ac.Member("a", ac.Beam(element, 0.5, H, W, 5))
    b = ac.Member("b", ac.Beam(element, 0.5, H, W, 4, geometry=Straight(origin=(0.5, 0.0), direction=(0.0, 1.0))))
    structure = Structure((a, b), (Joint("rigid", "a", "b"),))
    load = ac.PointForce(at=0.5, value=(3.0, -10.0), member="b")
    return ac.Model(structure, mat, [ac.Clamp(0.0, member="a")], [load])


def _small_blocks(monkeypatch) -> None:
    """Blocks, pieces and runs a few entries long, so that every seam of the block-wise assembly is crossed."""
    monkeypatch.setattr(scatter, "_PIECE", 5)
    monkeypatch.setattr(scatter, "_ELEMENT_BLOCK", 3)
    monkeypatch.setattr(scatter, "_MIN_RUN", 2)
    monkeypatch.setattr(scatter, "_CCS_BLOCK", 7)


@pytest.mark.parametrize(("element", "n"), [("ne", 9), ("cable", 13)])
def test_gathers_give_the_bits_of_the_matrix_products(monkeypatch, element, n):
    """The old graph: ``grad = A_g vec(G_e)``, ``nonzeros(K) = A_h vec(H_e)`` with constant 0/1 matrices; the new
    one gathers from the element blocks in chunks.  Both sum each entry's contributions in the same order: equal to
    the last bit on random blocks."""
    _small_blocks(monkeypatch)
    model = cantilever(element, n)
    n_e = model.beam.element.n_dofs
    sc = assembly.Scatter.build(model.dofs.element_dofs(), model.free_index, model.n_free)
    rng = np.random.default_rng(1)
    chunks = [4] * (n // 4) + ([n % 4] if n % 4 else [])
    g_syms = [ca.MX.sym(f"g{i}", n_e, c) for i, c in enumerate(chunks)]
    h_syms = [ca.MX.sym(f"h{i}", n_e, n_e * c) for i, c in enumerate(chunks)]
    g_vals = [rng.standard_normal((n_e, c)) for c in chunks]
    h_vals = [rng.standard_normal((n_e, n_e * c)) for c in chunks]
    new_g = ca.Function("g", g_syms, [sc.gradient(g_syms)])(*g_vals)
    new_k = ca.Function("k", h_syms, [sc.tangent(h_syms)])(*h_vals)
    g_all = ca.MX.sym("g", n_e * n)
    h_all = ca.MX.sym("h", n_e * n_e * n)
    old_g = ca.Function("g", [g_all], [sc.grad @ g_all])(np.concatenate([v.ravel(order="F") for v in g_vals]))
    old_k = ca.Function("k", [h_all], [sc.hess @ h_all])(np.concatenate([v.ravel(order="F") for v in h_vals]))
    assert new_k.sparsity() == sc.sparsity and sc.hess.shape[0] == sc.sparsity.nnz()
    np.testing.assert_array_equal(np.array(new_g).ravel(), np.array(old_g).ravel())
    np.testing.assert_array_equal(np.array(new_k.nonzeros()), np.array(old_k).ravel())
    # every free entry of every element block lands once; the clamped node's entries are dropped
    loc = model.free_index[model.dofs.element_dofs()]
    assert sc.hess.nnz() == int(np.sum(np.sum(loc >= 0, axis=1) ** 2))


def test_the_tangent_pattern_is_the_union_of_the_element_blocks():
    model = cantilever("ne", 6)
    sc = model.scatter
    dense = np.zeros((model.n_free, model.n_free), dtype=bool)
    for idx in model.free_index[model.dofs.element_dofs()]:
        idx = idx[idx >= 0]
        dense[np.ix_(idx, idx)] = True
    np.testing.assert_array_equal(np.array(ca.DM(sc.sparsity, 1.0)) != 0, dense)


@pytest.mark.parametrize("make", [lambda: cantilever("ne", 11), jointed], ids=["beam", "jointed"])
def test_the_model_functions_do_not_depend_on_the_chunk_sizes(monkeypatch, make):
    """Residual and tangent of a model mapped in one chunk and in chunks of 3 elements (joints: through the
    coefficient matrices, the chunks concatenated) are equal to the last bit."""
    x = 1e-3 * np.random.default_rng(2).standard_normal(make().n_free)

    def evaluate(chunk: int):
        monkeypatch.setattr(assembly, "MAP_CHUNK", chunk)
        model = make()
        f = model.functions
        args = (x, 0.8, model.mat, 0.0, model.p_default)
        return np.array(f.residual(*args)).ravel(), np.array(f.tangent(*args).nonzeros())

    r1, k1 = evaluate(4096)
    _small_blocks(monkeypatch)
    r3, k3 = evaluate(3)
    np.testing.assert_array_equal(r3, r1)
    np.testing.assert_array_equal(k3, k1)


# the tip u_y at 10^4 elements with the constant-matrix assembly this one replaces (compiled, Newton, accepted on
# the step; same machine), and the Richardson extrapolation of the tips at 10^3, 10^4, 10^5 elements
# (benchmarks/README.md, "The paper's `ne` element to 10^5 elements", order 0.95)
TIP_10K_BEFORE = -0.01998926630664365
TIP_RICHARDSON = -0.0199893312


def test_ten_thousand_ne_elements_solve_to_the_tip_of_before():
    """10^4 `ne` elements through the block-wise assembly (compiled where cached, 2 chunks and a remainder):
    converged on the step, the tip equals the old assembly's to 1e-12 relative (both stop within xtol = 1e-10
    scaled of the same point; measured: to the last bit), and lies within its discretisation error of the
    extrapolated tip (3.2e-6 relative measured, 5e-6 allowed), closer than 10^3 elements' (2.9e-5)."""
    sol = ac.solve_static(cantilever("ne", 10_000, compiled=True), ac.Newton())
    assert sol.status.ok and sol.criterion in ("step", "stalled step")
    tip = float(sol.tip()["displacement"][1])
    assert tip == pytest.approx(TIP_10K_BEFORE, rel=1e-12)
    assert tip == pytest.approx(TIP_RICHARDSON, rel=5e-6)

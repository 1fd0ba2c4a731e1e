"""A transcription is a class with a contract: the registry chooses it by name, it returns an NLP
description and writes nothing of the problem's; the integrator's declared ``ocp_blocks`` chooses the step
blocks, and the blocks' ``supports_direct`` (not their type) decides whether "direct" applies.

Reference values: single shooting and the direct transcription (one step per interval) are two NLPs of
the same discrete problem (the direct constraints are the residual the single-shooting rootfinder zeroes),
so their optima agree to the solvers' tolerances (IPOPT 1e-8, rootfinder steps 1e-10, scaled)."""

import ast
import importlib.util
from dataclasses import dataclass
from typing import ClassVar

import casadi as ca
import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.control import Control, OptimalControl
from ancf_casadi.control.nlp import NlpLayout, TranscribedNLP, Transcription, TranscriptionInputs
from ancf_casadi.control.steps import BLOCKS, RadauBlocks, StepBlocks, step_blocks
from ancf_casadi.control.transcriptions import TRANSCRIPTIONS, Direct
from ancf_casadi.solvers.dynamics import BDF2, GeneralizedAlpha, RadauIIA, System

N, TARGET = 4, 0.05
N_REACH = 6  # direct on 4 intervals ends infeasible (it did before the transcriptions were classes)


def cantilever() -> ac.Model:
    """2 cable elements, clamped, a tip force F(t) in y (nearly linear: a few IPOPT iterations)."""
    beam = ac.Beam("cable", 1.0, 0.01, 0.1, 2)
    loads = [ac.PointForce(1.0, (0.0, 1.0), param="F")]
    return ac.Model(beam, ac.Material(ac.Law.PLANE_STRESS, 2e9, 0.3, 7750.0), [ac.Clamp(0.0)], loads)


@dataclass(frozen=True)
class DeclaredAlpha(GeneralizedAlpha):
    """An alpha-family integrator under a name the library does not know: only its declaration counts."""

    name = "declared_alpha"
    ocp_blocks: ClassVar[str | None] = "alpha"


@dataclass(frozen=True)
class NoBlocks(GeneralizedAlpha):
    """An alpha-family stepper that declares no blocks: refused, whatever its stepper's type."""

    ocp_blocks: ClassVar[str | None] = None


def test_the_registry_chooses_a_transcription_class_by_its_name():
    assert list(TRANSCRIPTIONS) == ["single", "shooting", "direct"]
    for name, cls in TRANSCRIPTIONS.items():
        assert issubclass(cls, Transcription) and cls.name == name


def test_the_transcriptions_do_not_import_the_problem():
    for module in ("ancf_casadi.control.transcriptions", "ancf_casadi.control.nlp", "ancf_casadi.control.steps"):
        spec = importlib.util.find_spec(module)
        assert spec is not None and spec.origin is not None
        tree = ast.parse(open(spec.origin).read())
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert "ancf_casadi.control.ocp" not in imported, module


def contract_inputs(model: ac.Model, steps: int) -> TranscriptionInputs:
    blocks = step_blocks(System(model, GeneralizedAlpha()))
    S = ca.MX.sym
    U, mat, zsc, T = S("U", 1, N + 1), S("mat", 3), S("zsc", 3 * blocks.n), S("T")
    p_base = ca.DM(model.p_default)

    def pvec(u):
        return ca.repmat(0 * p_base, 1, u.shape[1]) + u

    return TranscriptionInputs(
        blocks=blocks,
        interval=blocks.interval(steps, pvec, 1),
        intervals=N,
        steps=steps,
        horizon=T,
        controls=U,
        linear=(True,),
        pvec=pvec,
        x0=np.zeros(blocks.n),
        v0=np.zeros(blocks.n),
        mat=mat,
        state_scale=zsc,
    )


@pytest.mark.parametrize("name", list(TRANSCRIPTIONS))
def test_a_transcription_declares_its_variables_and_returns_the_nlp_on_them(name):
    m = 2
    inputs = contract_inputs(cantilever(), m)
    transcription = TRANSCRIPTIONS[name]()
    layout = transcription.layout(inputs)
    assert isinstance(layout, NlpLayout)
    variables = [ca.MX.sym(f"var{i}", *v.shape) for i, v in enumerate(layout.variables)]
    scales = [ca.MX.sym(f"par{i}", s.weights.size) for i, s in enumerate(layout.scales)]
    nlp = transcription.transcribe(inputs, variables, scales)
    assert isinstance(nlp, TranscribedNLP)
    n, K = inputs.blocks.n, N * m
    assert nlp.states.shape == (3 * n, N + 1)
    exprs = [nlp.states] + [c.expr for c in nlp.constraints]
    if nlp.step_states is not None:
        exprs.append(nlp.step_states)
    free = {s.name() for e in exprs for s in ca.symvar(e)}
    assert free <= {"U", "mat", "zsc", "T"} | {s.name() for s in variables + scales}, free
    rows = sum(c.expr.numel() for c in nlp.constraints)
    count = {"single": 0, "shooting": 3 * n * N, "direct": 3 * n * K}[name]
    assert sum(v.numel() for v in variables) == rows == count
    if name == "direct":
        assert nlp.step_states is not None and nlp.step_states.shape == (3 * n, K + 1)
        assert [s.numel() for s in scales] == [n]
    # the warm start's guesses: the rollout at the variables' step nodes over the states' scales
    rollout = np.arange(3 * n * (K + 1), dtype=float).reshape(3 * n, K + 1)
    for v in layout.variables:
        guess = v.guess(rollout, np.full(3 * n, 2.0))
        assert guess.shape == v.shape and guess[0, -1] == rollout[0, K] / 2


def test_the_integrator_s_declared_blocks_choose_them():
    model = cantilever()
    assert BLOCKS == {"alpha": StepBlocks, "radau": RadauBlocks}
    assert type(step_blocks(System(model, DeclaredAlpha()))) is StepBlocks
    assert type(step_blocks(System(model, RadauIIA()))) is RadauBlocks
    for integrator in (NoBlocks(), BDF2()):
        with pytest.raises(ValueError, match=rf"^integrator: .*{type(integrator).__name__}"):
            OptimalControl(model, (Control("F", -1, 1),), N, 1.0, integrator)


def test_direct_is_for_the_blocks_that_support_it():
    assert StepBlocks.supports_direct and not RadauBlocks.supports_direct
    model = cantilever()
    assert Direct.accepts(step_blocks(System(model, GeneralizedAlpha())))
    assert not Direct.accepts(step_blocks(System(model, RadauIIA())))
    with pytest.raises(ValueError, match="^transcription: 'direct' .*Radau IIA.*'single' or 'shooting'$"):
        OptimalControl(model, (Control("F", -1, 1),), N, 1.0, RadauIIA(), transcription="direct")


def reach(transcription: str):
    ocp = OptimalControl(cantilever(), (Control("F", -10, 10),), N_REACH, 1.0, transcription=transcription)
    out = ocp.outputs
    ocp.subject_to(out.point(ocp.x(-1), 1.0)[1] == TARGET)
    ocp.minimize(ocp.effort() + 100 * out.kinetic(ocp.v(-1)))
    ocp.warm_start(np.full((1, N_REACH + 1), 2.5))
    return ocp.solve()


def test_single_shooting_and_direct_find_the_same_optimum():
    single, direct = reach("single"), reach("direct")
    assert single.success and direct.success, (single.status, direct.status)
    assert direct.n_variables > single.n_variables  # the states are variables of the direct NLP
    assert direct.objective == pytest.approx(single.objective, rel=1e-8)
    assert np.abs(direct.u - single.u).max() < 1e-5  # controls of order 1 N, bound 10 N
    assert np.abs(direct.x - single.x).max() < 1e-8

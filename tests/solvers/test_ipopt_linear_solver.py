"""IPOPT's linear solver checked when the solver is prepared: one it cannot load (an HSL solver without its
library) is a ValueError naming the key the user wrote, before any solve or load halving."""

import pytest

import ancf_casadi as ac
from ancf_casadi.solvers.ipopt import linear_solver_refusal

MISSING = pytest.mark.skipif(linear_solver_refusal("ma57") is None, reason="MA57 is installed here")


def cantilever() -> ac.Model:
    return ac.Model(
        ac.Beam("ne", 1.0, 0.1, 0.1, 2), ac.plane_stress(2e7, 0.3), [ac.Clamp(0.0)], [ac.PointForce(1.0, (0.0, -1.0))]
    )


def test_the_built_in_solver_is_accepted():
    assert linear_solver_refusal("mumps") is None
    prepared = ac.Ipopt().prepare(cantilever())
    assert prepared.solver is not None


@MISSING
def test_an_unloadable_solver_in_ipopt_options_is_refused_when_prepared():
    with pytest.raises(ValueError, match="^ipopt_options.linear_solver: IPOPT cannot load 'ma57'"):
        ac.Ipopt(ipopt_options={"linear_solver": "ma57"}).prepare(cantilever())


@MISSING
def test_an_unloadable_solver_as_the_option_is_refused_when_prepared():
    with pytest.raises(ValueError, match="^linear_solver: IPOPT cannot load 'ma57'"):
        ac.Ipopt(linear_solver="ma57").prepare(cantilever())


@MISSING
def test_solve_static_refuses_it_before_any_step():
    with pytest.raises(ValueError, match="^ipopt_options.linear_solver: "):
        ac.solve_static(cantilever(), ac.Ipopt(ipopt_options={"linear_solver": "ma57"}), steps=4)

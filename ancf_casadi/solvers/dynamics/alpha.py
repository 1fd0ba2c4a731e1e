"""The alpha family: generalized-alpha (Chung & Hulbert 1993), HHT (Hilber, Hughes & Taylor 1977) and
Newmark's method.  One step Function serves the family: its coefficients (alpha_m, alpha_f, beta, gamma)
and the step size are inputs.  The unknown is x_{n+1}, with the exact sparse Jacobian from AD; the local
error estimate for step control is h^2 |beta - 1/6| |a_{n+1} - a_n| (Zienkiewicz & Xie 1991)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import casadi as ca
import numpy as np

from ancf_casadi.solvers.dynamics.base import COMPILED_LINSOL, Newton, NewtonFunctions, State, Step
from ancf_casadi.status import Status

if TYPE_CHECKING:
    from ancf_casadi.solvers.dynamics.protocols import StepSystem


def update(x1, x0, v0, a0, h, beta, gamma):
    """Newmark's update (a_{n+1}, v_{n+1}) from x_{n+1}: the same code on casadi symbols and numpy arrays."""
    a1 = (x1 - x0 - h * v0 - h**2 * (0.5 - beta) * a0) / (beta * h**2)
    v1 = v0 + h * ((1 - gamma) * a0 + gamma * a1)
    return a1, v1


def step_graph(system: StepSystem) -> tuple[list, list[str], ca.MX, ca.MX]:
    """(inputs, names, residual, Jacobian) of the alpha-family step of ``system``, its unknown x_{n+1} first."""
    n, npf, S = system.n, system.n_fixed, ca.MX.sym
    x1, x0, v0, a0, f0 = S("x1", n), S("x0", n), S("v0", n), S("a0", n), S("f0", n)
    h, cf, mat, t1, p = S("h"), S("coef", 4), S("mat", 3), S("t1"), S("p", system.n_params)
    up1, ap1, ap0 = S("up1", npf), S("ap1", npf), S("ap0", npf)
    am, af, beta, gamma = cf[0], cf[1], cf[2], cf[3]
    R1 = system.residual(x1, up1, mat, t1, p)
    K1 = system.tangent(x1, up1, mat, t1, p)
    Mff, Mfp = ca.MX(system.M_ff), ca.MX(system.M_fp)
    a1, v1 = update(x1, x0, v0, a0, h, beta, gamma)
    res = Mff @ ((1 - am) * a1 + am * a0) + (1 - af) * R1 + af * f0
    jac = ((1 - am) / (beta * h**2)) * Mff + (1 - af) * K1
    if npf:
        res += Mfp @ ((1 - am) * ap1 + am * ap0)
    if system.C is not None:
        C = ca.MX(system.C)
        res += C @ ((1 - af) * v1 + af * v0)
        jac += (1 - af) * gamma / (beta * h) * C
    names = ["x1", "x0", "v0", "a0", "f0", "h", "coef", "up1", "ap1", "ap0", "mat", "t1", "p"]
    inputs = [x1, x0, v0, a0, f0, h, cf, up1, ap1, ap0, mat, t1, p]
    return inputs, names, res, jac


class AlphaStepper:
    """The step Function of the alpha family for one system, and its Newton loop (an
    :class:`~.protocols.AlphaScheme`: chunked runs and the whole-trajectory Function build on it)."""

    def __init__(self, system: StepSystem, coefficients: tuple[float, float, float, float]):
        self.system = system
        self.coefficients = coefficients
        # conservative loads: a symmetric step Jacobian, factorised by casadi's sparse LDL^T where the step is
        # compiled, which exploits the symmetry; QR otherwise (benchmarks/bench_dyn_scaling.py compares them)
        linsol = "ldl" if system.model.conservative else COMPILED_LINSOL
        self.functions = NewtonFunctions("alpha_step", *step_graph(system), system.step_compile, linsol)
        self.function = self.functions.function
        # the inputs fixed for the system (coefficients, material) are set once, not every step
        self.functions.set_all(*[None] * 6, coefficients, *[None] * 3, system.mat)
        beta = coefficients[2]
        self._est_factor = abs(beta - 1.0 / 6.0) / system.scale

    def graph(self) -> tuple[list, list[str], ca.MX, ca.MX]:
        """(inputs, names, residual, Jacobian) of the step (:func:`step_graph`)."""
        return step_graph(self.system)

    def update(self, x1, x0, v0, a0, h, coefficients=None):
        """Newmark's (a_{n+1}, v_{n+1}) with the beta and gamma of ``coefficients`` (alpha_m, alpha_f, beta,
        gamma; symbols or numbers), by default this stepper's."""
        c = self.coefficients if coefficients is None else coefficients
        return update(x1, x0, v0, a0, h, c[2], c[3])

    def initial(self, t: float, x: np.ndarray, v: np.ndarray, p: np.ndarray | None = None) -> State:
        s = self.system
        up, _, _ = s.support(t)
        return State(t, x, v, s.acceleration(x, v, t, p), s.force(x, up, t, p))

    def step(self, state: State, h: float, newton: Newton, p: np.ndarray | None = None) -> Step:
        s = self.system
        t1 = state.t + h
        up1, _, ap1 = s.support(t1)
        _, _, ap0 = s.support(state.t)
        x, v, a = state.x, state.v, state.a
        p = s.p_default if p is None else p
        self.functions.set_all(None, x, v, a, state.f, h, None, up1, ap1, ap0, None, t1, p)
        safe = x + h * v  # the start where the extrapolated acceleration misleads Newton (base.safe_start)
        x1, it, status = newton.solve(self.functions, safe + 0.5 * h**2 * a, s.scale, (h,), safe)
        if status is not Status.CONVERGED:
            return Step(None, status, it, detail=f"Newton failed at t = {t1:g} (h = {h:g})")
        _, _, beta, gamma = self.coefficients
        a1, v1 = update(x1, x, v, a, h, beta, gamma)
        est = h**2 * float(abs((a1 - a) * self._est_factor).max(initial=0.0))
        return Step(State(t1, x1, v1, a1, s.force(x1, up1, t1, p), h), status, it, est)


class _AlphaFamily:
    order = 2
    estimates_error = True
    compiles_step: ClassVar[bool] = True  # with model.compiled, the whole step is compiled
    chunkable: ClassVar[bool] = True  # the stepper is an AlphaScheme: chunked runs, the whole trajectory
    ocp_blocks: ClassVar[str | None] = "alpha"  # the optimal control's block scheme for this family

    def coefficients(self) -> tuple[float, float, float, float]:
        raise NotImplementedError

    def stepper(self, system: StepSystem) -> AlphaStepper:
        return AlphaStepper(system, self.coefficients())


@dataclass(frozen=True)
class GeneralizedAlpha(_AlphaFamily):
    """Chung–Hulbert generalized-alpha; ``rho_inf`` in [0, 1] is the spectral radius at infinite frequency
    (1: no dissipation, 0: asymptotic annihilation)."""

    rho_inf: float = 0.8
    name = "generalized_alpha"
    options = ("rho_inf",)

    def __post_init__(self) -> None:
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf: must lie in [0, 1], got {self.rho_inf}")

    @property
    def dissipative(self) -> bool:
        return self.rho_inf < 1.0

    def coefficients(self) -> tuple[float, float, float, float]:
        r = self.rho_inf
        am, af = (2 * r - 1) / (r + 1), r / (r + 1)
        gamma = 0.5 - am + af
        return am, af, 0.25 * (1 - am + af) ** 2, gamma


@dataclass(frozen=True)
class HHT(_AlphaFamily):
    """Hilber–Hughes–Taylor alpha method, ``alpha`` in [0, 1/3] (0: trapezoidal rule)."""

    alpha: float = 0.1
    name = "hht"
    options = ("alpha",)

    def __post_init__(self) -> None:
        if not 0.0 <= self.alpha <= 1.0 / 3.0:
            raise ValueError(f"alpha: must lie in [0, 1/3], got {self.alpha}")

    @property
    def dissipative(self) -> bool:
        return self.alpha > 0

    def coefficients(self) -> tuple[float, float, float, float]:
        a = self.alpha
        return 0.0, a, 0.25 * (1 + a) ** 2, 0.5 + a


@dataclass(frozen=True)
class Newmark(_AlphaFamily):
    """Newmark's method; the default (beta, gamma) = (1/4, 1/2) is the trapezoidal rule: second order,
    unconditionally stable for linear problems, no numerical dissipation."""

    beta: float = 0.25
    gamma: float = 0.5
    name = "newmark"
    options = ("beta", "gamma")

    def __post_init__(self) -> None:
        if self.gamma < 0.5 or self.beta < 0.25 * (self.gamma + 0.5) ** 2 - 1e-12:
            raise ValueError(
                f"beta: (beta, gamma) = ({self.beta}, {self.gamma}) is not unconditionally stable; "
                "need gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4"
            )

    @property
    def order(self) -> int:  # type: ignore[override]
        return 2 if abs(self.gamma - 0.5) < 1e-12 else 1

    @property
    def dissipative(self) -> bool:
        return self.gamma > 0.5

    def coefficients(self) -> tuple[float, float, float, float]:
        return 0.0, 0.0, self.beta, self.gamma

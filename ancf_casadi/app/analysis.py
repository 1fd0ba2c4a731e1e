"""The ``[analysis]`` table of a scene: a static solve, an equilibrium path or a dynamic run, each with its
options (:class:`StaticAnalysis`, :class:`PathAnalysis`, :class:`DynamicAnalysis`)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from ancf_casadi.app.scene_tables import SceneError, check_table, under
from ancf_casadi.solvers.continuation import ArcLength, LoadControl
from ancf_casadi.solvers.dynamics import Adaptive, Rayleigh
from ancf_casadi.solvers.dynamics.registry import integrator_from_options, integrator_options
from ancf_casadi.solvers.dynamics.substeps import check_halvings
from ancf_casadi.solvers.statics import Ipopt, Newton


class AnalysisKind(enum.Enum):
    STATIC = "static"
    PATH = "path"
    DYNAMIC = "dynamic"


@dataclass(frozen=True)
class StaticAnalysis:
    """Solve at the full load (``lambda_end``), stepping the load automatically when a step fails."""

    steps: int = 1
    lambda_end: float = 1.0
    solver: Ipopt | Newton = Ipopt()
    max_time: float | None = None  # wall-time bound (s); None: from the size estimate (:func:`time_budget`)


@dataclass(frozen=True)
class PathAnalysis:
    """Trace the equilibrium path from the unloaded beam to ``lambda_end``."""

    method: ArcLength | LoadControl
    lambda_end: float = 1.0
    monitor: float | None = None  # X of the centreline point reported as "tip" (default: the free end)


@dataclass(frozen=True)
class DynamicAnalysis:
    """Integrate from the reference at rest (or the preloaded state) over [0, t_end]."""

    integrator: object
    t_end: float
    dt: float
    adaptive: Adaptive | None = None
    damping: Rayleigh | None = None
    halvings: int = 0  # a failed fixed step is split at most this many times (simulate's ``halvings``)


# the smallest scaled local error an adaptive step can be asked for: round-off in the error estimate (the
# difference of two solutions of size 1) is about 1e-16 times the condition of the step's Newton matrix
MIN_ADAPTIVE_TOL = 1e-12
_DYNAMIC = ("kind", "t_end", "dt", "integrator", "adaptive_tol", "rayleigh_mass", "rayleigh_stiffness", "halvings")
DYNAMIC_KEYS = set(_DYNAMIC) | integrator_options()


def _number(d: dict, key: str, default=None, positive: bool = True) -> float:
    v = d.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise SceneError(f"analysis.{key}: must be a {'positive ' if positive else ''}finite number, got {v!r}")
    return float(v)


def _dynamic(d: dict) -> DynamicAnalysis:
    check_table(d, "analysis", DYNAMIC_KEYS, {"kind", "t_end", "dt"})
    name = d.get("integrator", "generalized_alpha")
    try:
        integ = integrator_from_options(name, {k: d[k] for k in integrator_options() if k in d})
    except ValueError as exc:
        raise under("analysis", exc, {}) from None
    adaptive = None
    if "adaptive_tol" in d:
        tol = _number(d, "adaptive_tol")
        if tol < MIN_ADAPTIVE_TOL:  # the step shrinks until the solve breaks down: refuse it here
            raise SceneError(
                f"analysis.adaptive_tol: a scaled local error below {MIN_ADAPTIVE_TOL:g} cannot be met in double "
                f"precision, got {tol!r}"
            )
        adaptive = Adaptive(tol=tol)
    damping = None
    if "rayleigh_mass" in d or "rayleigh_stiffness" in d:
        try:
            damping = Rayleigh(
                _number(d, "rayleigh_mass", 0.0, positive=False), _number(d, "rayleigh_stiffness", 0.0, positive=False)
            )
        except ValueError as exc:  # Rayleigh's fields are mass and stiffness: "mass: must not be negative"
            raise SceneError(f"analysis.rayleigh_{exc}") from None
    try:
        halvings = check_halvings(d.get("halvings", 0))
    except ValueError as exc:
        raise under("analysis", exc, {}) from None
    return DynamicAnalysis(integ, _number(d, "t_end"), _number(d, "dt"), adaptive, damping, halvings)


def analysis_from_table(data: dict) -> StaticAnalysis | PathAnalysis | DynamicAnalysis:
    if not isinstance(data, dict):
        raise SceneError("analysis: must be a table")
    try:
        kind = AnalysisKind(data.get("kind"))
    except ValueError:
        known = "static, path, dynamic"
        raise SceneError(f"analysis.kind: unknown analysis {data.get('kind')!r}; known: {known}") from None
    if kind is AnalysisKind.DYNAMIC:
        return _dynamic(data)
    d = check_table(
        data,
        "analysis",
        {"kind", "steps", "lambda_end", "solver", "tol", "max_iter", "method", "monitor", "max_time"},
        {"kind"},
    )
    if kind is AnalysisKind.PATH and "max_time" in d:
        raise SceneError("analysis.max_time: only a 'static' analysis takes this key")
    for key in ("method", "monitor"):
        if kind is not AnalysisKind.PATH and key in d:
            raise SceneError(f"analysis.{key}: only a 'path' analysis takes this key")
    monitor = d.get("monitor")
    if monitor is not None and (isinstance(monitor, bool) or not isinstance(monitor, (int, float))):
        raise SceneError(f"analysis.monitor: must be a number (X of a centreline point), got {monitor!r}")
    steps = d.get("steps", 1)
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise SceneError(f"analysis.steps: must be a positive integer, got {steps!r}")
    lam = d.get("lambda_end", 1.0)
    if isinstance(lam, bool) or not isinstance(lam, (int, float)) or not math.isfinite(lam):
        raise SceneError(f"analysis.lambda_end: must be a finite number, got {lam!r}")
    tol = d.get("tol", 1e-10)
    if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not tol > 0:
        raise SceneError(f"analysis.tol: must be a positive number, got {tol!r}")
    max_iter = d.get("max_iter", 200)
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 1:
        raise SceneError(f"analysis.max_iter: must be a positive integer, got {max_iter!r}")
    default_solver = "ipopt" if kind is AnalysisKind.STATIC else "newton"
    name = d.get("solver", default_solver)
    solvers: dict[str, Ipopt | Newton] = {
        "ipopt": Ipopt(tol=tol, max_iter=max_iter),
        "newton": Newton(tol=tol, max_iter=max_iter),
    }
    if name not in solvers:
        raise SceneError(f"analysis.solver: unknown solver {name!r}; known: ipopt, newton")
    if kind is AnalysisKind.STATIC:
        max_time = _number(d, "max_time") if "max_time" in d else None
        return StaticAnalysis(steps, float(lam), solvers[name], max_time)
    if lam == 0.0:
        raise SceneError("analysis.lambda_end: a path from the unloaded beam needs a nonzero end load factor")
    if "steps" not in d:
        steps = 20
    method = d.get("method", "arclength")
    if method == "arclength":
        if "solver" in d and name != "newton":
            raise SceneError("analysis.solver: the arc-length corrector is Newton on the bordered system")
        return PathAnalysis(ArcLength(ds=abs(lam) / steps, ds_max=max(abs(lam) / steps * 10, 0.5)), float(lam), monitor)
    if method == "load":
        return PathAnalysis(LoadControl(steps=steps, corrector=solvers[name]), float(lam), monitor)
    raise SceneError(f"analysis.method: unknown method {method!r}; known: arclength, load")

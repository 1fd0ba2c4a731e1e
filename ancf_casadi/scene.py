"""Scene files (TOML): a beam, its material, supports, loads and the analysis to run.

The format is documented in the README.  Every error names the offending key (``beam.elements``,
``load[1].value``) and is raised before any graph is built.
"""

from __future__ import annotations

import enum
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .constraints import Clamp, Pin, Prescribed, Symmetry
from .dofs import DofMap
from .loads import Gravity, PointForce, PointMoment
from .materials import Material, paper_shear_factor
from .mesh import Beam
from .model import Model
from .solvers.continuation import ArcLength, LoadControl
from .solvers.dynamics import BDF2, HHT, RK4, Adaptive, GeneralizedAlpha, Newmark, RadauIIA, Rayleigh
from .solvers.statics import Ipopt, Newton, solve_static


class SceneError(ValueError):
    """A scene file error; the message starts with the offending key."""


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


@dataclass(frozen=True)
class Scene:
    """A model and its analysis; ``preloads`` (if any) are applied first and removed again (IPOPT, which
    finds minima), and the analysis starts from the state they leave behind, e.g. a buckled arch."""

    model: Model
    analysis: StaticAnalysis | PathAnalysis | DynamicAnalysis
    preloads: tuple = ()

    def start(self) -> np.ndarray | None:
        """The initial unknowns: None (the reference) or the state left by the preloads."""
        if not self.preloads:
            return None
        m = self.model
        pre = Model(m.beam, m.material, m.constraints, self.preloads, m.threads)
        loaded = solve_static(pre, Ipopt())
        return solve_static(Model(m.beam, m.material, m.constraints, (), m.threads), Ipopt(), x0=loaded.x).x


def _reraise(where: str, exc: ValueError, keys: dict[str, str]) -> SceneError:
    msg = str(exc)
    param, sep, rest = msg.partition(":")
    if sep and " " not in param.strip():
        key = keys.get(param.strip(), param.strip())
        return SceneError(f"{where}.{key}:{rest}")
    return SceneError(f"{where}: {msg}")


def _table(data: dict, name: str, allowed: set[str], required: set[str] = frozenset()) -> dict:
    if not isinstance(data, dict):
        raise SceneError(f"{name}: must be a table")
    for k in data:
        if k not in allowed:
            raise SceneError(f"{name}.{k}: unknown key; allowed: {', '.join(sorted(allowed))}")
    for k in sorted(required):
        if k not in data:
            raise SceneError(f"{name}.{k}: missing")
    return data


def _beam(data: dict) -> Beam:
    d = _table(
        data,
        "beam",
        {"element", "length", "height", "width", "elements"},
        {"element", "length", "height", "width", "elements"},
    )
    try:
        return Beam(d["element"], d["length"], d["height"], d["width"], d["elements"])
    except ValueError as exc:
        raise _reraise("beam", exc, {"n_elements": "elements"}) from None


def _material(data: dict) -> Material:
    d = _table(data, "material", {"law", "E", "nu", "density", "shear_factor"}, {"law", "E", "nu"})
    ks = d.get("shear_factor", 1.0)
    if ks == "paper":
        nu = d["nu"]
        if not isinstance(nu, (int, float)) or not -1 < nu < 0.5:
            raise SceneError(f"material.nu: Poisson's ratio must lie in (-1, 0.5), got {nu!r}")
        ks = paper_shear_factor(nu)
    elif isinstance(ks, str) or isinstance(ks, bool):
        raise SceneError(f"material.shear_factor: must be 'paper' or a number, got {ks!r}")
    try:
        return Material(d["law"], d["E"], d["nu"], d.get("density"), ks)
    except ValueError as exc:
        raise _reraise("material", exc, {}) from None


def _constraint(i: int, data: dict):
    where = f"constraint[{i}]"
    d = _table(data, where, {"kind", "at", "preset", "free", "component", "value"}, {"kind"})
    kind = d["kind"]
    try:
        if kind == "prescribed":
            for key in ("at", "component", "value"):
                if key not in d:
                    raise SceneError(f"{where}.{key}: missing")
            return Prescribed(d["at"], d["component"], d["value"])
        extra = {"component", "value"} & set(d)
        if extra:
            raise SceneError(f"{where}.{sorted(extra)[0]}: only a prescribed constraint takes this key")
        if kind == "clamp":
            free = d.get("free", ())
            if not isinstance(free, (list, tuple)) or not all(isinstance(s, str) for s in free):
                raise SceneError(f"{where}.free: must be a list of strings like 'r_Y-.y'")
            return Clamp(d.get("at", 0.0), d.get("preset", "full"), tuple(free))
        extra = {"preset", "free"} & set(d)
        if extra:
            raise SceneError(f"{where}.{sorted(extra)[0]}: only a clamp takes this key")
        if kind == "pin":
            return Pin(d.get("at", 0.0))
        if kind == "symmetry":
            return Symmetry()
    except ValueError as exc:
        if isinstance(exc, SceneError):
            raise
        raise _reraise(where, exc, {}) from None
    raise SceneError(f"{where}.kind: unknown constraint {kind!r}; known: clamp, pin, symmetry, prescribed")


def _load(i: int, data: dict, table: str = "load"):
    where = f"{table}[{i}]"
    d = _table(data, where, {"kind", "at", "value", "formulation"}, {"kind", "value"})
    kind = d["kind"]
    if kind in ("force", "moment") and "at" not in d:
        raise SceneError(f"{where}.at: missing")
    if kind == "force":
        return PointForce(d["at"], d["value"])
    if kind == "moment":
        try:
            return PointMoment(d["at"], d["value"], d.get("formulation", "rotation"))
        except ValueError as exc:
            raise _reraise(where, exc, {}) from None
    if kind == "gravity":
        if "at" in d:
            raise SceneError(f"{where}.at: gravity acts on the whole beam; remove 'at'")
        return Gravity(d["value"])
    raise SceneError(f"{where}.kind: unknown load {kind!r}; known: force, moment, gravity")


DYNAMIC_KEYS = {
    "kind",
    "t_end",
    "dt",
    "integrator",
    "rho_inf",
    "alpha",
    "beta",
    "gamma",
    "adaptive_tol",
    "rayleigh_mass",
    "rayleigh_stiffness",
}


def _number(d: dict, key: str, default=None, positive: bool = True) -> float:
    v = d.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise SceneError(f"analysis.{key}: must be a {'positive ' if positive else ''}finite number, got {v!r}")
    return float(v)


def _dynamic(d: dict) -> DynamicAnalysis:
    _table(d, "analysis", DYNAMIC_KEYS, {"kind", "t_end", "dt"})
    name = d.get("integrator", "generalized_alpha")
    options = {
        "generalized_alpha": {"rho_inf"},
        "hht": {"alpha"},
        "newmark": {"beta", "gamma"},
        "bdf2": set(),
        "radau_iia": set(),
        "rk4": set(),
    }
    if name not in options:
        raise SceneError(f"analysis.integrator: unknown integrator {name!r}; known: {', '.join(options)}")
    for key in ("rho_inf", "alpha", "beta", "gamma"):
        if key in d and key not in options[name]:
            raise SceneError(f"analysis.{key}: not an option of integrator {name!r}")
    try:
        if name == "generalized_alpha":
            integ = GeneralizedAlpha(_number(d, "rho_inf", 0.8, positive=False))
        elif name == "hht":
            integ = HHT(_number(d, "alpha", 0.1, positive=False))
        elif name == "newmark":
            integ = Newmark(_number(d, "beta", 0.25), _number(d, "gamma", 0.5))
        else:
            integ = {"bdf2": BDF2, "radau_iia": RadauIIA, "rk4": RK4}[name]()
    except ValueError as exc:
        if isinstance(exc, SceneError):
            raise
        raise _reraise("analysis", exc, {}) from None
    adaptive = Adaptive(tol=_number(d, "adaptive_tol")) if "adaptive_tol" in d else None
    damping = None
    if "rayleigh_mass" in d or "rayleigh_stiffness" in d:
        damping = Rayleigh(
            _number(d, "rayleigh_mass", 0.0, positive=False), _number(d, "rayleigh_stiffness", 0.0, positive=False)
        )
    return DynamicAnalysis(integ, _number(d, "t_end"), _number(d, "dt"), adaptive, damping)


def _analysis(data: dict) -> StaticAnalysis | PathAnalysis | DynamicAnalysis:
    if not isinstance(data, dict):
        raise SceneError("analysis: must be a table")
    try:
        kind = AnalysisKind(data.get("kind"))
    except ValueError:
        known = "static, path, dynamic"
        raise SceneError(f"analysis.kind: unknown analysis {data.get('kind')!r}; known: {known}") from None
    if kind is AnalysisKind.DYNAMIC:
        return _dynamic(data)
    d = _table(
        data, "analysis", {"kind", "steps", "lambda_end", "solver", "tol", "max_iter", "method", "monitor"}, {"kind"}
    )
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
    solvers = {"ipopt": Ipopt(tol=tol, max_iter=max_iter), "newton": Newton(tol=tol, max_iter=max_iter)}
    if name not in solvers:
        raise SceneError(f"analysis.solver: unknown solver {name!r}; known: ipopt, newton")
    if kind is AnalysisKind.STATIC:
        return StaticAnalysis(steps, float(lam), solvers[name])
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


def scene_from_dict(data: dict) -> Scene:
    """Build and validate a scene from parsed TOML."""
    _table(data, "scene", {"beam", "material", "constraint", "load", "preload", "analysis"}, {"beam", "material"})
    beam = _beam(data["beam"])
    material = _material(data["material"])
    constraints = [_constraint(i, c) for i, c in enumerate(_list(data.get("constraint", []), "constraint"))]
    loads = [_load(i, ld) for i, ld in enumerate(_list(data.get("load", []), "load"))]
    preloads = [_load(i, ld, "preload") for i, ld in enumerate(_list(data.get("preload", []), "preload"))]
    analysis = _analysis(data.get("analysis", {"kind": "static"}))
    if isinstance(analysis, DynamicAnalysis) and material.density is None:
        raise SceneError("material.density: a dynamic analysis needs the density")
    corrector = (
        analysis.solver
        if isinstance(analysis, StaticAnalysis)
        else getattr(getattr(analysis, "method", None), "corrector", None)
    )
    if isinstance(corrector, Ipopt):
        for i, ld in enumerate(loads):
            if isinstance(ld, PointMoment) and not ld.conservative:
                raise SceneError(f"load[{i}].formulation: 'eq22' is not conservative; use solver = 'newton'")
    dofs = DofMap(beam)
    if isinstance(analysis, PathAnalysis) and analysis.monitor is not None:
        try:
            beam.locate(analysis.monitor, "monitor")
        except ValueError as exc:
            raise _reraise("analysis", exc, {}) from None
    if material.law.dim != beam.dim:
        raise SceneError(
            f"material.law: {material.law.value!r} is for {material.law.dim}D elements; "
            f"element {beam.element.name!r} is {beam.dim}D"
        )
    for i, c in enumerate(constraints):
        try:
            c.fixed_dofs(dofs)
        except ValueError as exc:
            raise _reraise(f"constraint[{i}]", exc, {}) from None
    for table, items in (("load", loads), ("preload", preloads)):
        for i, ld in enumerate(items):
            try:
                ld.validate(dofs)
            except ValueError as exc:
                raise _reraise(f"{table}[{i}]", exc, {}) from None
            if isinstance(ld, Gravity) and material.density is None:
                raise SceneError(f"material.density: {table}[{i}] (gravity) needs the density")
    try:
        model = Model(beam, material, constraints, loads)
    except ValueError as exc:
        raise SceneError(f"scene: {exc}") from None
    return Scene(model, analysis, tuple(preloads))


def _list(value, name: str) -> list:
    if isinstance(value, dict):
        return [value]
    if not isinstance(value, list):
        raise SceneError(f"{name}: must be an array of tables ([[{name}]])")
    return value


def load_scene(path: str | Path) -> Scene:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SceneError(f"scene: no such file {str(path)!r}") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"scene: not valid TOML ({exc})") from None
    return scene_from_dict(data)

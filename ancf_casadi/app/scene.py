"""Scene files (TOML): a beam, its material, supports, loads and the analysis to run.

The format is documented in the README.  Every error names the offending key (``beam.elements``,
``load[1].value``) and is raised before any graph is built.  Supports and loads are read through the
registries :data:`ancf_casadi.model.constraints.SUPPORTS` and :data:`ancf_casadi.model.loads.LOADS`: a ``kind`` names
a class, the other keys are its fields, and the model validates them (its errors come back under the key).
"""

from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
from dataclasses import MISSING, dataclass
from pathlib import Path

import numpy as np

from ancf_casadi import diagnostics
from ancf_casadi.app import scene_members
from ancf_casadi.app.auto import TEMPLATE_ELEMENT, AutoModel, from_table
from ancf_casadi.app.scene_members import SceneError
from ancf_casadi.kernels.materials import Material, paper_shear_factor
from ancf_casadi.model.constraints import SUPPORTS
from ancf_casadi.model.loads import LOADS, PointMoment
from ancf_casadi.model.mesh import Beam
from ancf_casadi.model.model import ItemError, Model
from ancf_casadi.model.structure import Structure
from ancf_casadi.solvers.continuation import ArcLength, LoadControl
from ancf_casadi.solvers.dynamics import Adaptive, Rayleigh
from ancf_casadi.solvers.dynamics.registry import integrator_from_options, integrator_options
from ancf_casadi.solvers.dynamics.substeps import check_halvings
from ancf_casadi.solvers.statics import Ipopt, Newton, solve_static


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


@dataclass(frozen=True)
class Scene:
    """A model and its analysis; ``preloads`` (if any) are applied first and removed again (IPOPT, which
    finds minima), and the analysis starts from the state they leave behind, e.g. a buckled arch."""

    model: Model
    analysis: StaticAnalysis | PathAnalysis | DynamicAnalysis
    preloads: tuple = ()
    auto: AutoModel | None = None  # choose element and mesh to a tolerance ([model] auto = true)

    def start(self) -> np.ndarray | None:
        """The initial unknowns: None (the reference) or the state left by the preloads."""
        if not self.preloads:
            return None
        m = self.model
        pre = Model(m.beam, m.material, m.constraints, self.preloads, m.threads, m.compiled)
        loaded = solve_static(pre, Ipopt())
        return solve_static(Model(m.beam, m.material, m.constraints, (), m.threads, m.compiled), Ipopt(), x0=loaded.x).x


def _reraise(where: str, exc: ValueError, keys: dict[str, str]) -> SceneError:
    msg = str(exc)
    param, sep, rest = msg.partition(":")
    if sep and " " not in param.strip():
        key = keys.get(param.strip(), param.strip())
        return SceneError(f"{where}.{key}:{rest}")
    return SceneError(f"{where}: {msg}")


_table = scene_members.check_table


def _beam(data: dict, template: str | None = None) -> Beam:
    """The beam; with a ``template`` element (a model chosen to a tolerance) element and mesh may be omitted."""
    return scene_members.beam(data, "beam", template)


def _material(data: dict) -> Material:
    d = _table(data, "material", {"law", "E", "nu", "density", "shear_factor", "measure"}, {"law", "E", "nu"})
    ks = d.get("shear_factor", 1.0)
    if ks == "paper":
        nu = d["nu"]
        if not isinstance(nu, (int, float)) or not -1 < nu < 0.5:
            raise SceneError(f"material.nu: Poisson's ratio must lie in (-1, 0.5), got {nu!r}")
        ks = paper_shear_factor(nu)
    elif isinstance(ks, str) or isinstance(ks, bool):
        raise SceneError(f"material.shear_factor: must be 'paper' or a number, got {ks!r}")
    try:
        return Material(d["law"], d["E"], d["nu"], d.get("density"), ks, d.get("measure", "green"))
    except ValueError as exc:
        raise _reraise("material", exc, {}) from None


def _frozen(value):
    """TOML arrays as tuples (loads and supports are hashable frozen dataclasses)."""
    if isinstance(value, list):
        return tuple(_frozen(v) for v in value)
    return value


def _from_registry(where: str, data: dict, registry: dict[str, type], what: str):
    """An instance of the registered class of ``data["kind"]``, its keys the class's fields (the class
    validates the values; its errors come back under the key)."""
    if not isinstance(data, dict):
        raise SceneError(f"{where}: must be a table")
    if "kind" not in data:
        raise SceneError(f"{where}.kind: missing")
    kind = data["kind"]
    cls = registry.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise SceneError(f"{where}.kind: unknown {what} {kind!r}; known: {', '.join(registry)}")
    fields = [f for f in dataclasses.fields(cls) if f.init]
    required = {f.name for f in fields if f.default is MISSING and f.default_factory is MISSING}
    _table(data, where, {"kind"} | {f.name for f in fields}, required)
    try:
        return cls(**{k: _frozen(v) for k, v in data.items() if k != "kind"})
    except (TypeError, ValueError) as exc:
        if isinstance(exc, TypeError):
            raise SceneError(f"{where}: {exc}") from None
        raise _reraise(where, exc, {}) from None


def _constraint(i: int, data: dict):
    return _from_registry(f"constraint[{i}]", data, SUPPORTS, "constraint")


def _load(i: int, data: dict, table: str = "load"):
    return _from_registry(f"{table}[{i}]", data, LOADS, "load")


_DYNAMIC = ("kind", "t_end", "dt", "integrator", "adaptive_tol", "rayleigh_mass", "rayleigh_stiffness", "halvings")
DYNAMIC_KEYS = set(_DYNAMIC) | integrator_options()


def _number(d: dict, key: str, default=None, positive: bool = True) -> float:
    v = d.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise SceneError(f"analysis.{key}: must be a {'positive ' if positive else ''}finite number, got {v!r}")
    return float(v)


def _dynamic(d: dict) -> DynamicAnalysis:
    _table(d, "analysis", DYNAMIC_KEYS, {"kind", "t_end", "dt"})
    name = d.get("integrator", "generalized_alpha")
    try:
        integ = integrator_from_options(name, {k: d[k] for k in integrator_options() if k in d})
    except ValueError as exc:
        raise _reraise("analysis", exc, {}) from None
    adaptive = Adaptive(tol=_number(d, "adaptive_tol")) if "adaptive_tol" in d else None
    damping = None
    if "rayleigh_mass" in d or "rayleigh_stiffness" in d:
        damping = Rayleigh(
            _number(d, "rayleigh_mass", 0.0, positive=False), _number(d, "rayleigh_stiffness", 0.0, positive=False)
        )
    try:
        halvings = check_halvings(d.get("halvings", 0))
    except ValueError as exc:
        raise _reraise("analysis", exc, {}) from None
    return DynamicAnalysis(integ, _number(d, "t_end"), _number(d, "dt"), adaptive, damping, halvings)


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


def scene_from_dict(data: dict) -> Scene:
    """Build and validate a scene from parsed TOML."""
    _table(
        data,
        "scene",
        {"beam", "member", "joint", "material", "constraint", "load", "preload", "analysis", "model"},
        {"material"},
    )
    if ("beam" in data) == ("member" in data):
        raise SceneError("beam: give one [beam] table or [[member]] tables, one of them")
    if "joint" in data and "member" not in data:
        raise SceneError("joint: joints join [[member]] tables")
    try:
        auto = from_table(data.get("model", {}))
    except ValueError as exc:
        raise SceneError(str(exc)) from None
    template = None
    if auto is not None:
        spatial = isinstance(data["material"], dict) and data["material"].get("law") == "isotropic"
        template = TEMPLATE_ELEMENT[3 if spatial else 2]
    if "member" in data:
        if auto is not None:
            raise SceneError("model.auto: the automatic choice of element and mesh takes a single [beam]")
        beam: Beam | Structure = scene_members.structure(data["member"], data.get("joint", []))
    else:
        beam = _beam(data["beam"], template)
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
    for table, items in (("load", loads), ("preload", preloads)):
        for i, ld in enumerate(items):
            if not ld.conservative and (table == "preload" or isinstance(corrector, Ipopt)):
                key, name = ("formulation", "eq22") if isinstance(ld, PointMoment) else ("kind", ld.kind)
                fix = "use solver = 'newton'" if table == "load" else "preloads are solved by IPOPT (minima)"
                raise SceneError(f"{table}[{i}].{key}: {name!r} is not conservative; {fix}")
            if ld.time_dependent and (table == "preload" or not isinstance(analysis, DynamicAnalysis)):
                raise SceneError(f"{table}[{i}].history: a history needs a dynamic analysis; give 'value'")
    if isinstance(analysis, PathAnalysis) and analysis.monitor is not None:
        try:
            (beam.members[-1].beam if isinstance(beam, Structure) else beam).locate(analysis.monitor, "monitor")
        except ValueError as exc:
            raise _reraise("analysis", exc, {}) from None
    model = _model(beam, material, constraints, loads, "load")
    _model(beam, material, constraints, preloads, "preload")
    _check_runnable(model, analysis, bool(preloads))
    return Scene(model, analysis, tuple(preloads), auto)


# a scene's static solve ends within this many seconds, or 3 times the size estimate if that is longer
MIN_TIME_BUDGET_S = 40.0


def time_budget(model: Model, analysis: StaticAnalysis) -> float:
    """The wall-time bound of a scene's static solve: ``analysis.max_time``, or else the larger of
    :data:`MIN_TIME_BUDGET_S` and 3 times the estimated time (:func:`ancf_casadi.diagnostics.estimate`)."""
    if analysis.max_time is not None:
        return analysis.max_time
    return max(MIN_TIME_BUDGET_S, 3.0 * diagnostics.estimate(model, load_steps=analysis.steps).seconds)


SIZE_KEYS = {"steps": "analysis.steps", "dt": "analysis.dt", "n_elements": "beam.elements"}


def _check_runnable(model: Model, analysis, preloaded: bool) -> None:
    """Refuse, before any graph is built, a scene that no solver can run: supports that leave the beam free
    to translate in a static analysis, and sizes beyond this machine (:mod:`ancf_casadi.diagnostics`)."""
    try:
        if isinstance(analysis, DynamicAnalysis):
            diagnostics.check_size(model, time_steps=math.ceil(analysis.t_end / analysis.dt))
        elif isinstance(analysis, StaticAnalysis):
            diagnostics.check_size(model, load_steps=analysis.steps)
            diagnostics.check_precision(model)
        else:
            diagnostics.check_size(model, load_steps=getattr(analysis.method, "steps", 1))
            diagnostics.check_precision(model)
        if not isinstance(analysis, DynamicAnalysis) or preloaded:  # after the size: it builds the reference
            diagnostics.check_supports(model)
    except ValueError as exc:
        param, _, rest = str(exc).partition(":")
        if param == "constraints":
            raise SceneError(f"constraint:{rest}") from None
        key = SIZE_KEYS.get(param, "scene")
        if key == "beam.elements" and isinstance(model.beam, Structure):
            key = "member"  # the members' elements together
        raise SceneError(f"{key}:{rest}") from None


def _model(beam: Beam | Structure, material: Material, constraints: list, loads: list, table: str) -> Model:
    """The model, its validation errors under the scene's keys."""
    try:
        return Model(beam, material, tuple(constraints), tuple(loads))
    except ItemError as exc:
        where = f"constraint[{exc.index}]" if exc.group == "constraints" else f"{table}[{exc.index}]"
        param, _, rest = str(exc).partition(":")
        if param == "density":
            raise SceneError(f"material.density: {where}{rest}") from None
        raise _reraise(where, exc, {}) from None
    except ValueError as exc:
        param, _, _ = str(exc).partition(":")
        if param in ("law", "density", "measure"):
            raise _reraise("material", exc, {}) from None
        raise SceneError(f"scene: {exc}") from None


def _list(value, name: str) -> list:
    if isinstance(value, dict):
        return [value]
    if not isinstance(value, list):
        raise SceneError(f"{name}: must be an array of tables ([[{name}]])")
    return value


def load_scene(path: str | Path) -> Scene:
    """Read, parse and validate a scene file; every failure is a :class:`SceneError` naming ``scene``."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise SceneError(f"scene: no such file {str(path)!r}") from None
    except IsADirectoryError:
        raise SceneError(f"scene: {str(path)!r} is a folder, not a scene file") from None
    except UnicodeDecodeError as exc:
        raise SceneError(f"scene: {str(path)!r} is not UTF-8 text (byte {exc.start}); save it as UTF-8") from None
    except OSError as exc:
        raise SceneError(f"scene: cannot read {str(path)!r} ({exc.strerror or exc})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"scene: not valid TOML ({exc})") from None
    return scene_from_dict(data)

"""The statics, IPOPT, diagnostics and results import one another one way only, and the status is a leaf.

Read from the source (every import counts: at the top, in a function, under ``TYPE_CHECKING``).  Before
``ancf_casadi/status.py``, ``diagnostics.sanity`` imported ``_scaling`` from ``solvers.ipopt`` and
``diagnostics.precision`` imported ``solvers.refine``, ``solvers.ipopt`` imported ``_step_function`` from
``solvers.statics`` and ``solvers.statics`` the diagnostics: the five modules were one cycle.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "ancf_casadi"
# the modules of the cycle, and those the fix added between them
STATICS = (
    "ancf_casadi.diagnostics",
    "ancf_casadi.diagnostics.sanity",
    "ancf_casadi.diagnostics.precision",
    "ancf_casadi.diagnostics.scaling",
    "ancf_casadi.results.solution",
    "ancf_casadi.solvers.ipopt",
    "ancf_casadi.solvers.statics",
    "ancf_casadi.solvers.continuation",
    "ancf_casadi.solvers.newton_step",
    "ancf_casadi.status",
)


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _imports(name: str) -> list[tuple[str, str | None]]:
    """(module imported, name taken from it or None) for every import of the package in module ``name``."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: list[tuple[str, str | None]] = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, None) for a in node.names if a.name.split(".")[0] == "ancf_casadi"]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            if base.split(".")[0] == "ancf_casadi":
                out += [(base, a.name) for a in node.names]
    return out


def _target(module: str, what: str | None) -> str:
    """The module of the package an import makes ``name`` depend on (a submodule if that is what it takes)."""
    full = f"{module}.{what}" if what else module
    t = full if full in MODULES else module
    while t not in MODULES and "." in t:
        t = t.rsplit(".", 1)[0]
    return t


def _graph() -> dict[str, set[str]]:
    return {m: {_target(b, a) for b, a in _imports(m)} - {m} for m in MODULES}


def test_the_status_and_the_progress_are_leaves():
    for name in ("ancf_casadi.status", "ancf_casadi.progress"):
        assert _imports(name) == [], name


@pytest.mark.parametrize("name", sorted(m for m in MODULES if m.startswith("ancf_casadi.diagnostics")))
def test_the_diagnostics_import_no_solver_and_no_result(name):
    above = ("solvers", "results", "selection", "control", "app")
    bad = [t for t in (_target(b, a) for b, a in _imports(name)) if t.split(".")[1] in above]
    assert bad == [], f"{name} imports {bad}"


def test_no_module_of_the_statics_is_on_a_cycle():
    graph = _graph()
    for start in STATICS:
        seen, todo = set(), list(graph[start])
        while todo:
            m = todo.pop()
            if m not in seen:
                seen.add(m)
                todo += graph[m]
        assert start not in seen, f"{start} is on a cycle with some of {sorted(seen & set(STATICS))}"


def test_the_statics_import_no_private_name_of_another_module():
    bad = [
        (name, b, a)
        for name in STATICS
        if name in MODULES  # (also on the code before the fix, which had no scaling and no newton_step)
        for b, a in _imports(name)
        if a is not None and a.startswith("_") and f"{b}.{a}" not in MODULES
    ]
    assert bad == []


def test_the_public_names_stay_exported():
    import ancf_casadi as ac
    from ancf_casadi import status
    from ancf_casadi.results.solution import StaticSolution

    assert ac.Status is status.Status and ac.SolveError is status.SolveError and ac.StaticSolution is StaticSolution
    err = ac.SolveError(ac.Status.DIVERGED, "at lam = 0.5")
    assert str(err) == "diverged: diverged (non-finite or growing residual); at lam = 0.5" and err.solution is None

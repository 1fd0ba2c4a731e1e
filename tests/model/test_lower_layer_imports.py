"""The imports of the lower layers go one way: kernels and elements, then model, assembly, results (and the
independent references in analytic).  Every import counts, at module level, inside a function or under
``if TYPE_CHECKING:``: each is an edge of the import graph."""

import ast
import pathlib

import pytest

import ancf_casadi

ROOT = pathlib.Path(ancf_casadi.__file__).parent

# the packages a package's modules may import (its own included)
ALLOWED = {
    "kernels": {"kernels"},
    "elements": {"kernels", "elements"},
    "model": {"kernels", "elements", "model"},
    "assembly": {"kernels", "elements", "model", "assembly"},
    # the solvers build the solution records: results import no solver (the status reads the diagnostics)
    "results": {"kernels", "elements", "model", "assembly", "diagnostics", "results"},
    "analytic": {"kernels", "model", "analytic"},
}
# the model class builds its Functions, scatter and mass through the assembly (which reads a model through
# its protocol and does not import the class)
EXCEPTIONS = {("ancf_casadi.model.model", "assembly")}


def module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: pathlib.Path) -> list[tuple[str, str]]:
    """(module imported, name) of every ``ancf_casadi`` import in the file (name empty for ``import m``)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out += [(node.module, a.name) for a in node.names]
        elif isinstance(node, ast.Import):
            out += [(a.name, "") for a in node.names]
    return [(m, n) for m, n in out if m == "ancf_casadi" or m.startswith("ancf_casadi.")]


def package_files(package: str) -> list[pathlib.Path]:
    return sorted((ROOT / package).glob("*.py"))


def edges() -> dict[str, set[str]]:
    """Module -> the modules of the lower layers it imports (a name that is a module counts as that module)."""
    known = {module_name(p) for pkg in ALLOWED for p in package_files(pkg)}
    graph: dict[str, set[str]] = {}
    for pkg in ALLOWED:
        for path in package_files(pkg):
            here = module_name(path)
            targets = graph.setdefault(here, set())
            for mod, name in imports(path):
                full = f"{mod}.{name}"
                target = full if full in known else mod
                if target in known and target != here:
                    targets.add(target)
    return graph


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_a_lower_package_imports_only_the_layers_below(package):
    assert package_files(package)
    upward = []
    for path in package_files(package):
        here = module_name(path)
        for mod, _ in imports(path):
            parts = mod.split(".")
            target = parts[1] if len(parts) > 1 else ""  # "": the public API, the top of the package
            if target not in ALLOWED[package] and (here, target) not in EXCEPTIONS:
                upward.append(f"{here} -> {mod}")
    assert not upward


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_no_module_of_a_lower_package_imports_a_private_name_of_another(package):
    private = []
    for path in package_files(package):
        for mod, name in imports(path):
            if name.startswith("_") and not name.startswith("__"):
                private.append(f"{module_name(path)}: {name} from {mod}")
    assert not private


def test_the_lower_layers_import_graph_has_no_cycle():
    graph = edges()
    assert "ancf_casadi.model.dofs" in graph["ancf_casadi.assembly.functions"]  # the scan sees the edges
    state: dict[str, int] = {}  # 1 on the path, 2 done
    cycles = []

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(path[path.index(nxt) :] + [nxt] if nxt in path else [node, nxt])
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for start in sorted(graph):
        if start not in state:
            visit(start, [start])
    assert not cycles

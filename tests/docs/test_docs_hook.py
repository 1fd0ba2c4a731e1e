"""The docs build hook generates its registry tables from the installed package (needs the docs extra)."""

from __future__ import annotations

import importlib.util
from importlib.metadata import entry_points
from pathlib import Path

import pytest

import ancf_casadi as ac
from ancf_casadi.solvers.dynamics.registry import INTEGRATORS

pytest.importorskip("mkdocs")

HOOKS = Path(__file__).resolve().parents[2] / "docs" / "hooks.py"


def hooks():
    spec = importlib.util.spec_from_file_location("docs_hooks", HOOKS)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_registry_page_lists_every_registered_name():
    page = hooks().registries_page()
    names = [*ac.ELEMENTS, *ac.LOADS, *ac.SUPPORTS, *INTEGRATORS]
    names += [ep.name for ep in entry_points(group="ancf_casadi.studies")]
    missing = [n for n in names if f"| `{n}` |" not in page]
    assert not missing
    rows = [line for line in page.splitlines() if line.startswith("| `")]
    assert len(rows) == len(names)  # one row each, nothing else


def test_table_cells_escape_pipes():
    h = hooks()
    assert h.table(("a",), [("x | y",)]).splitlines()[-1] == "| x \\| y |"

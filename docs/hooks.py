"""MkDocs hook: pages generated at build time from the installed package.

* ``reference/registries.md``: the tables of the registries (elements, loads, supports, integrators and the
  studies of the ``ancf_casadi.studies`` entry points), read from the package, never written by hand;
* ``gallery.md`` and its figures: every script in ``docs/examples/`` is run in a temporary folder (a failing
  script fails the build) and the page shows its docstring, its figure and its code;
* ``img/work_precision_elastica.png``: the figure that ``studies/figures/`` holds.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import os
import subprocess
import sys
import tempfile
from importlib.metadata import entry_points
from pathlib import Path

from mkdocs.config.defaults import MkDocsConfig
from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "docs" / "examples"
STUDY_FIGURES = {"img/work_precision_elastica.png": ROOT / "studies" / "figures" / "work_precision_elastica.png"}
EXAMPLE_TIMEOUT_S = 300
# the gallery's order (scripts not named here follow, by name)
ORDER = ("cantilever_elastica", "rollup", "arch_limit_point", "pendulum", "identify_stiffness")


def first_paragraph(doc: str | None) -> str:
    """The first paragraph of a docstring on one line, as Markdown (rST ``code`` to `code`)."""
    text = (doc or "").strip().split("\n\n")[0]
    return " ".join(line.strip() for line in text.splitlines()).replace("``", "`")


def cell(text: object) -> str:
    """``text`` for a Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def table(header: tuple[str, ...], rows: list[tuple[object, ...]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def field_names(cls: type) -> str:
    if not dataclasses.is_dataclass(cls):
        return ""
    return ", ".join(f"`{f.name}`" for f in dataclasses.fields(cls))


def registries_page() -> str:
    """The registry tables of the installed package."""
    import ancf_casadi as ac
    from ancf_casadi.solvers.dynamics.registry import INTEGRATORS

    out = [
        "# Registries\n",
        "Generated at build time from the installed package: `ac.ELEMENTS`, `ac.LOADS`, `ac.SUPPORTS`,",
        "`ancf_casadi.solvers.dynamics.registry.INTEGRATORS` and the `ancf_casadi.studies` entry points.",
        "A scene names them by the keys in the first column.\n",
        "## Elements\n",
        '`element = "..."` in a scene\'s `[beam]`; `ancf-casadi elements --json` prints the same.\n',
    ]
    rows: list[tuple[object, ...]] = []
    for name, element in ac.ELEMENTS.items():
        s = element.summary()
        coords = ", ".join(s["coordinates_per_node"])
        rows.append((f"`{name}`", s["label"], s["dim"], coords, s["n_coordinates"], s["description"]))
    out.append(table(("name", "label", "dim", "coordinates per node", "coordinates", "description"), rows))
    for title, key, registry in (
        ("Loads", "[[load]]", ac.LOADS),
        ("Supports", "[[constraint]]", ac.SUPPORTS),
    ):
        out.append(f"## {title}\n")
        out.append(f"`kind = \"...\"` in a scene's `{key}` tables; the other keys are the class's fields.\n")
        rows = [
            (f"`{kind}`", f"`ac.{cls.__name__}`", field_names(cls), first_paragraph(cls.__doc__))
            for kind, cls in registry.items()
        ]
        out.append(table(("kind", "class", "fields", "what it is"), rows))
    out.append("## Integrators\n")
    out.append('`integrator = "..."` in a dynamic scene\'s `[analysis]`.\n')
    rows = []
    for name, cls in INTEGRATORS.items():
        default = cls()
        rows.append(
            (f"`{name}`", f"`ac.{cls.__name__}`", default.order, default.dissipative, first_paragraph(cls.__doc__))
        )
    out.append(table(("name", "class", "order", "dissipative", "what it is"), rows))
    out.append("## Studies\n")
    out.append("`ancf-casadi study NAME` runs one (see [Studies](../studies.md)).\n")
    rows = []
    for ep in sorted(entry_points(group="ancf_casadi.studies"), key=lambda e: e.name):
        module = importlib.import_module(ep.value)
        rows.append((f"`{ep.name}`", getattr(module, "TITLE", ""), f"`{ep.value}`"))
    out.append(table(("study", "what it computes", "module"), rows))
    return "\n".join(out)


def run_example(script: Path, out_dir: Path) -> Path:
    """Run ``script`` in ``out_dir``; returns the PNG it saved there."""
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=out_dir,
        env=env,
        capture_output=True,
        text=True,
        timeout=EXAMPLE_TIMEOUT_S,
        check=False,
    )
    if done.returncode != 0:
        raise PluginError(f"gallery: {script.name} failed:\n{done.stderr[-3000:]}")
    png = out_dir / f"{script.stem}.png"
    if not png.is_file():
        raise PluginError(f"gallery: {script.name} saved no {png.name}")
    return png


def gallery_position(script: Path) -> tuple[int, str]:
    return (ORDER.index(script.stem) if script.stem in ORDER else len(ORDER), script.stem)


def gallery(config: MkDocsConfig, files: Files) -> str:
    """Run the examples, add their figures to ``files``; returns the gallery page."""
    out = [
        "# Gallery\n",
        "Short user scripts on the public API (`import ancf_casadi as ac`). Each saves the figure shown;",
        "the site's build runs them, and `tests/docs/test_examples.py` checks what each computes against its",
        "reference. Run one with `python docs/examples/NAME.py`.\n",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        scripts = sorted(EXAMPLES.glob("*.py"), key=gallery_position)
        for script in scripts:
            png = run_example(script, Path(tmp))
            uri = f"examples/{png.name}"
            files.append(File.generated(config, uri, content=png.read_bytes()))
            source = script.read_text(encoding="utf-8")
            doc = " ".join((ast.get_docstring(ast.parse(source)) or "").split())
            title, colon, rest = doc.partition(": ")
            if not colon or len(title) > 60:  # no short title before a colon: the script's name
                title, rest = script.stem.replace("_", " ").capitalize(), doc
            out += [
                f"## {title}\n",
                rest[:1].upper() + rest[1:] + "\n",
                f"![{title}]({uri})\n",
                f'??? example "`docs/examples/{script.name}`"\n',
                "    ```python",
                *[("    " + line).rstrip() for line in source.splitlines()],
                "    ```\n",
            ]
    return "\n".join(out)


def on_files(files: Files, config: MkDocsConfig) -> Files:
    files.append(File.generated(config, "reference/registries.md", content=registries_page()))
    files.append(File.generated(config, "gallery.md", content=gallery(config, files)))
    for uri, path in STUDY_FIGURES.items():
        files.append(File.generated(config, uri, abs_src_path=str(path)))
    return files

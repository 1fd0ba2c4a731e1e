"""Table 2: slender cantilever under a 10 N tip force: every element and mesh beside the paper's values."""

from __future__ import annotations

from pathlib import Path

from . import static_tables
from ._cli import study_main

NAME = "table2"
TITLE = "Table 2: slender cantilever under a 10 N tip force"


def run(fast: bool = False, progress: bool | None = None) -> static_tables.TableResults:
    return static_tables.run_table("slender_force", fast=fast, progress=progress)


def save(results: static_tables.TableResults, out_dir: Path) -> list[Path]:
    return static_tables.save(results, out_dir, NAME)


def headline(results: static_tables.TableResults) -> str:
    return static_tables.headline(results)


if __name__ == "__main__":
    raise SystemExit(study_main(__import__(__name__)))

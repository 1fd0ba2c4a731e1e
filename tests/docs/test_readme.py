"""README.md: its Python code runs as printed, its scene parses, and its set-up commands are on the first
screen."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import ancf_casadi as ac

README = Path(__file__).resolve().parents[2] / "README.md"
TEXT = README.read_text(encoding="utf-8")


def blocks(language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", TEXT, re.S | re.M)


def test_readme_is_short_and_starts_with_the_set_up():
    lines = TEXT.splitlines()
    assert len(lines) <= 150
    first_screen = "\n".join(lines[:40])
    assert 'pip install ".[plot]" && ancf-casadi study paper' in first_screen
    assert 'pip install -e ".[test]" && python -m pytest' in first_screen
    assert "python -m pytest -m slow" in first_screen


def test_python_blocks_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    code = blocks("python")
    assert code
    namespace: dict = {}
    for block in code:
        exec(compile(block, str(README), "exec"), namespace)
    # Table 2 of the paper, NE with 10 elements: -0.01993731 m (printed to 8 decimals: half a unit is 5e-9)
    assert namespace["sol"].tip()["displacement"][1] == pytest.approx(-0.01993731, abs=5e-9)
    assert "-0.0199373" in capsys.readouterr().out
    assert (tmp_path / "cantilever.png").stat().st_size > 5_000


def test_scene_block_is_a_valid_scene(tmp_path):
    (scene,) = blocks("toml")
    path = tmp_path / "scene.toml"
    path.write_text(scene, encoding="utf-8")
    loaded = ac.load_scene(path)
    # the README says it is the beam of the scene file its solve command names: the same model
    named = ac.load_scene(README.parent / "studies" / "scenes" / "table2_ne10.toml")
    assert loaded.model.beam == named.model.beam
    assert loaded.model.constraints == named.model.constraints
    assert loaded.model.loads == named.model.loads
    assert list(loaded.model.mat) == list(named.model.mat)

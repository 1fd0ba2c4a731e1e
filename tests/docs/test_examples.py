"""The gallery scripts of docs/examples/: each runs as a user would run it, saves its figure, and computes
what its page claims, checked against a reference that does not come from the script."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"


def load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"gallery_{name}", EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(name: str, out: Path) -> dict:
    result = load(name).main(out)
    assert (out / f"{name}.png").stat().st_size > 10_000  # a figure with content, not an empty canvas
    return result


def test_every_example_is_tested():
    tested = {"cantilever_elastica", "rollup", "pendulum", "arch_limit_point", "identify_stiffness"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


def test_cantilever_matches_the_elastica(tmp_path):
    r = run("cantilever_elastica", tmp_path)
    # Mattiasson (1981), Int. J. Numer. Meth. Eng. 17, Table I, P L^2 / EI = 3: tip -ux/L = 0.25442,
    # -uy/L = 0.60325 (5 printed digits, so 5e-6 is their rounding); the elliptic-integral solution the
    # script compares with must agree with them.
    assert r["exact"][0] == pytest.approx(-0.25442, abs=6e-6)
    assert r["exact"][1] == pytest.approx(-0.60325, abs=6e-6)
    # The cable is extensible (axial strain P / EA = 2.5e-5 here) and discretised by 8 quintic elements; the
    # elastica study measured at most 1.4e-4 relative tip error for cable5 at 10 elements (P L^2/EI up to 10).
    # Measured here: 6.2e-5 on uy.
    for got, exact in zip(r["tip"], r["exact"], strict=True):
        assert got == pytest.approx(exact, rel=2e-4)


def test_rollup_follows_the_circle(tmp_path):
    r = run("rollup", tmp_path)
    for k, err, shape in zip(r["k"], r["errors"], r["shapes"], strict=True):
        # The exact inextensible arc of curvature 2 pi k / L (closed form, independent of the library)
        theta = 2 * math.pi * k
        tip = shape[-1]
        exact = (math.sin(theta) / theta, (1 - math.cos(theta)) / theta)
        # The rollup study measured a tip error of 6.6e-4 L for cable5 with 20 elements at k = 1, the worst k;
        # 1e-3 L leaves room for the extensible cable's axial strain.
        assert math.hypot(tip[0] - exact[0], tip[1] - exact[1]) < 1e-3
        assert err < 1e-3
    assert np.hypot(*r["shapes"][-1][-1]) < 1e-3  # at k = 1 the tip is back at the clamp


def test_pendulum_keeps_its_energy(tmp_path):
    r = run("pendulum", tmp_path)
    assert str(r["status"]).endswith("CONVERGED")
    total, kinetic = np.asarray(r["energies"]["total"]), np.asarray(r["energies"]["kinetic"])
    peak = kinetic.max()
    # Released from rest, the rigid pendulum's kinetic energy at the bottom would be m g L / 2 = 38.0 J; by
    # 0.6 s the beam has fallen most of the way, with some energy in bending.
    assert 25.0 < peak < 38.014
    # A conservative system under a dissipative integrator (generalized-alpha, rho_inf = 0.8): the total
    # energy never grows and loses little (measured: 2.5e-4 of the peak kinetic energy at most).
    assert total.max() - total[0] <= 1e-9 * peak
    assert total.min() - total[0] > -1e-3 * peak


def test_arch_passes_its_limit_point(tmp_path):
    r = run("arch_limit_point", tmp_path)
    # DaDeppo & Schmidt (1975) print the limit load P R^2 / EI = 8.97 (3 digits: +-0.005)
    assert abs(r["limit"] - 8.97) < 0.01
    # the exact extensible rod by shooting (the arch study's reference, ancf_casadi.analytic.arch_path): 8.9725;
    # measured 7.9e-5 relative with 16 cable5 elements, the parabola through path points ds apart
    assert r["limit"] == pytest.approx(8.9725, rel=2e-4)
    assert r["events"][0].kind.value == "limit_point"
    after = np.flatnonzero(r["load"] < r["limit"] - 1.0)
    assert not r["stable"][after[after > np.argmax(r["load"])]].any()  # the falling branch is unstable


def test_identification_recovers_the_modulus(tmp_path):
    r = run("identify_stiffness", tmp_path)
    # The data are the forward solution for E = 2e11 (the reference) plus noise of 1e-4 m: the estimate must
    # lie within 4 of its own standard deviations of it (measured: 0.12 with the script's fixed seed).
    assert abs(r["E"] - 2e11) < 4 * r["std"]
    # Linearised, std(E) / E = noise / |du/dlog E| over the 10 readings, about 1e-4 to 3e-4 here (measured
    # 2.1e-4): a far larger value would mean a wrong Jacobian or a wrong noise scale.
    assert 5e-5 < r["std"] / 2e11 < 1e-3
    # the tip reading is the elastica's at P L^2 / EI = 3 (Mattiasson 1981: -uy / L = 0.60325) within the noise
    assert r["clean"][-1] == pytest.approx(-0.60325, abs=5e-4)

import os

import numpy as np
import pytest
from models import ENV_STUDIES, cable_pendulum, compiled_run_requested, use_compiled_models

import ancf_casadi as ac


def pytest_addoption(parser):
    parser.addoption(
        "--compiled", action="store_true", help="run the tests on compiled models (same as ANCF_CASADI_COMPILE=1)"
    )


def pytest_configure(config):
    if compiled_run_requested(config.getoption("--compiled")):
        use_compiled_models()
    else:
        # the studies the tests run load compiled libraries from a warm cache but compile nothing
        os.environ.setdefault(ENV_STUDIES, "cached")


def law_for(element: ac.Element) -> ac.Law:
    return ac.Law.ISOTROPIC if element.dim == 3 else ac.Law.PLANE_STRESS


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


@pytest.fixture(scope="module")
def small_pendulum():
    """``models.cable_pendulum()``, built once per test module."""
    return cable_pendulum()


ALL_ELEMENTS = list(ac.ELEMENTS.values())


def run_cli(*args, timeout: float = 300):
    """Run ``ancf-casadi ARGS`` in a fresh interpreter; returns the CompletedProcess (text output)."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "ancf_casadi.app.cli", *map(str, args)], capture_output=True, text=True, timeout=timeout
    )

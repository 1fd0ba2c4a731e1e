import numpy as np
import pytest

import ancf_casadi as ac


def law_for(element: ac.Element) -> ac.Law:
    return ac.Law.ISOTROPIC if element.dim == 3 else ac.Law.PLANE_STRESS


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


ALL_ELEMENTS = list(ac.ELEMENTS.values())


def run_cli(*args, timeout: float = 300):
    """Run ``ancf-casadi ARGS`` in a fresh interpreter; returns the CompletedProcess (text output)."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "ancf_casadi.cli", *map(str, args)], capture_output=True, text=True, timeout=timeout
    )

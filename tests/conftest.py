import numpy as np
import pytest

import ancf_casadi as ac


def law_for(element: ac.Element) -> ac.Law:
    return ac.Law.ISOTROPIC if element.dim == 3 else ac.Law.PLANE_STRESS


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


ALL_ELEMENTS = list(ac.ELEMENTS.values())

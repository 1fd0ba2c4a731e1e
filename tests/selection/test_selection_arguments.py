"""The arguments of ac.choose_model under bad input: each refusal a ValueError naming the argument before
any model is solved."""

import math

import pytest
from models import CASES, build_model

import ancf_casadi as ac


@pytest.fixture(scope="module")
def model():
    return build_model(CASES["slender_force"], "ne", 2)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"tol": True}, "tol: must be a positive number"),
        ({"rtol": "1e-3"}, "rtol: must be a positive number"),
        ({"rtol": math.inf}, "rtol: must be a positive number"),
        ({"rtol": 1e-3, "section": None}, "section: "),
        ({"rtol": 1e-3, "quantity": 3}, "quantity: "),
        ({"rtol": 1e-3, "repeats": 0}, "repeats: must be an integer >= 1"),
        ({"rtol": 1e-3, "repeats": 2.0}, "repeats: "),
        ({"rtol": 1e-3, "max_elements": True}, "max_elements: "),
        ({"rtol": 1e-3, "t_end": "1"}, "t_end: must be a positive number"),
        ({"rtol": 1e-3, "t_end": 1.0, "dt": -1e-3}, "dt: must be a positive number"),
        ({"rtol": 1e-3, "t_end": 1.0, "dt": 2.0}, "dt: must lie in"),
        ({"rtol": 1e-3, "t_end": 1.0, "min_dt": 0.0}, "min_dt: must be a positive number"),
        ({"rtol": 1e-3, "t_end": 1.0, "dt": 1e-3, "min_dt": 1e-2}, "min_dt: must not exceed dt / 2"),
        ({"rtol": 1e-3, "t_end": 1.0, "integrators": ()}, "integrators: "),
        ({"rtol": 1e-3, "t_end": 1.0, "integrators": ("generalized_alpha",)}, "integrators: "),
    ],
)
def test_choose_model_refuses_bad_arguments_by_name(model, kwargs, match):
    with pytest.raises(ValueError, match=f"^{match}"):
        ac.choose_model(model, **kwargs)


@pytest.mark.parametrize(
    "desc, match",
    [
        ({"beam": 1.0, "material": None}, "beam: a mapping"),
        ({"beam": {"length": 1.0, "height": 0.1}, "material": None}, "beam.width: "),
    ],
)
def test_a_description_names_the_missing_beam_entry(desc, match):
    with pytest.raises(ValueError, match=f"^{match}"):
        ac.choose_model(desc, rtol=1e-3)

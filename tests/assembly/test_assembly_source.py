"""The assembly reads a model through :class:`~ancf_casadi.assembly.source.AssemblySource` only: it builds the
same Functions from an object that has nothing but the protocol's members, and no assembly module imports the
model class (which builds its Functions through the assembly)."""

import ast
import pathlib
from dataclasses import dataclass

import numpy as np
import pytest

import ancf_casadi as ac
from ancf_casadi.assembly import functions as assembly
from ancf_casadi.assembly.source import AssemblySource
from ancf_casadi.model.geometry import Straight
from ancf_casadi.model.structure import Joint, Structure

H = W = 0.01
PROTOCOL_ATTRIBUTES = tuple(name for name, v in vars(AssemblySource).items() if isinstance(v, property))


@dataclass(frozen=True)
class Pieces:
    """Only what the protocol states, copied from a model: the rest of the model is out of reach."""

    values: dict
    rows: tuple

    def __getattr__(self, name):
        try:
            return self.values[name]
        except KeyError:
            raise AttributeError(name) from None

    def coordinate_rows(self, which: str = "free"):
        return self.rows[0] if which == "free" else self.rows[1]


def pieces(model: ac.Model) -> Pieces:
    rows = (model.coordinate_rows("free"), model.coordinate_rows("fixed"))
    return Pieces({name: getattr(model, name) for name in PROTOCOL_ATTRIBUTES}, rows)


def beam_model() -> ac.Model:
    loads = [ac.PointMoment(1.0, 3.0, param="u"), ac.PointForce(1.0, (0.0, -1.0))]
    return ac.Model(ac.Beam("ne", 1.0, H, W, 4), ac.plane_stress(2e11, 0.3), [ac.Clamp(0.0)], loads)


def jointed_model() -> ac.Model:
    a = ac.Member("a", ac.Beam("cable", 0.5, H, W, 2))
    b = ac.Member("b", ac.Beam("cable", 0.5, H, W, 2, geometry=Straight(origin=(0.5, 0.0))))
    return ac.Model(
        Structure((a, b), (Joint("hinge", "a", "b"),)),
        ac.plane_stress(2e11, 0.3),
        [ac.Clamp(0.0, member="a")],
        [ac.PointForce(at=0.5, value=(0.0, -20.0), member="b")],
    )


def test_the_protocol_names_what_the_model_functions_read():
    assert {"dofs", "loads", "scatter", "compiled", "u_fixed"} <= set(PROTOCOL_ATTRIBUTES)


@pytest.mark.parametrize("make", [beam_model, jointed_model])
def test_the_functions_built_from_the_protocol_alone_equal_the_models(make, rng):
    """Same graph, same inputs: the residual and the tangent agree to the bit."""
    model = make()
    assert model.jointed == (make is jointed_model)
    got = assembly.model_functions(pieces(model))
    x = 1e-3 * rng.normal(size=model.n_free)
    p = 0.5 + np.arange(model.n_params)
    args = (x, 0.7, model.mat, 0.0, p)
    np.testing.assert_array_equal(np.asarray(got.residual(*args)), np.asarray(model.functions.residual(*args)))
    np.testing.assert_array_equal(np.asarray(got.tangent(*args)), np.asarray(model.functions.tangent(*args)))
    P, Pf = assembly.coordinate_maps(pieces(model))
    P0, Pf0 = assembly.coordinate_maps(model)
    np.testing.assert_array_equal(np.asarray(P), np.asarray(P0))
    np.testing.assert_array_equal(np.asarray(Pf), np.asarray(Pf0))


def test_an_attribute_outside_the_protocol_is_out_of_reach():
    with pytest.raises(AttributeError):
        _ = pieces(beam_model()).free_index


def test_no_other_assembly_module_imports_the_model_class():
    """The builders read a model through the protocol only.  Counting imports under ``if TYPE_CHECKING:``
    and inside functions: each is an edge of the import graph."""
    folder = pathlib.Path(assembly.__file__).parent
    imported = set()
    for path in folder.glob("*.py"):
        if path.name == "model.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                imported.add(node.module)
            elif isinstance(node, ast.Import):
                imported.update(a.name for a in node.names)
    assert "ancf_casadi.model.dofs" in imported  # the scan sees the assembly's imports
    assert "ancf_casadi.assembly.model" not in imported

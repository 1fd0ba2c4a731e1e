"""ancf_casadi: ANCF beam elements on CasADi.

Build a beam, support it, load it, solve::

    import ancf_casadi as ac
    beam = ac.Beam("ne", length=1.0, height=0.01, width=0.01, n_elements=10)
    mat = ac.plane_stress(E=2e11, nu=0.3, shear_factor=ac.paper_shear_factor(0.3))
    model = ac.Model(beam, mat, [ac.Clamp(0.0, "paper")], [ac.PointForce(1.0, (0.0, -10.0))])
    sol = ac.solve_static(model)           # IPOPT, exact sparse Hessian
    sol.tip()["displacement"]
"""

from . import analytic
from .constraints import Clamp, ClampPreset, Pin, Prescribed, Symmetry
from .elements import ELEMENTS, Element, get_element
from .kernel import element_kernel
from .loads import Gravity, MomentFormulation, PointForce, PointMoment
from .materials import Law, Material, isotropic, paper_shear_factor, plane_strain, plane_stress
from .mesh import Beam
from .model import Model, ModelFunctions
from .selection import choose_model
from .solution import SolveError, StaticSolution, Status
from .solvers.continuation import ArcLength, LoadControl, PathSolution, Predictor, continue_path
from .solvers.statics import Ipopt, Newton, solve_static

__version__ = "0.1.0"

__all__ = [
    "ArcLength",
    "Beam",
    "Clamp",
    "ClampPreset",
    "ELEMENTS",
    "Element",
    "Gravity",
    "Ipopt",
    "Law",
    "LoadControl",
    "Material",
    "Model",
    "ModelFunctions",
    "MomentFormulation",
    "Newton",
    "PathSolution",
    "Pin",
    "PointForce",
    "PointMoment",
    "Predictor",
    "Prescribed",
    "SolveError",
    "StaticSolution",
    "Status",
    "Symmetry",
    "analytic",
    "choose_model",
    "continue_path",
    "element_kernel",
    "get_element",
    "isotropic",
    "paper_shear_factor",
    "plane_strain",
    "plane_stress",
    "solve_static",
]

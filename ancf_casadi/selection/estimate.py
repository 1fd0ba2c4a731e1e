"""A posteriori error estimates of a quantity of interest: mesh refinement (Richardson) and step doubling.

Richardson: with the quantity ``q_h`` on meshes ``n_1 < n_2 < n_3`` (h = L / n) and ``q_h = q + C h^p``,
the observed order is ``p = log(|q_1 - q_2| / |q_2 - q_3|) / log(r)`` for a constant ratio r (solved by
bisection otherwise), and the error of the finest mesh is ``|q_2 - q_3| / ((h_2/h_3)^p - 1)``.
With two meshes, or when the observed order is implausible (the differences do not shrink, or p lies
outside [0.5, 2 p_nominal + 1]), the element's nominal order is used and the estimate says so.  Vector
quantities (a tip displacement, a tip history) use the Euclidean / max norm of the differences.

Nominal orders of the tip displacement, measured on the Table 2 cantilever (tip force 10 N) with Newton:
``ne``, ``patsh``, ``ne_ans``, ``omsh``: 2 (differences 4.2e-5, 1.0e-5, 2.6e-6, 6.5e-7 m from 10 to 160
elements); ``cable``: 4, conservatively (5.9e-5, 1.2e-6, 2.0e-8 m from 2 to 16 elements: observed 5.7);
``cable5``: 6 (converged to 1e-10 m with one element).  On the thick Table 5 beam every element converges
at order 1 (the clamp's stress singularity): the observed order, not the nominal one, is what the estimate
then relies on.

Step doubling: an integrator of order p run at dt and dt/2 has ``e(dt/2) ~ |q_dt - q_dt/2| / (2^p - 1)``
and ``e(dt) ~ |q_dt - q_dt/2| 2^p / (2^p - 1)`` (the max over the common stored times of the tip history).
The estimate of the coarse run is the robust one: its error dominates the difference, so it depends on the
assumed order only through the factor 2^p / (2^p - 1) (between 1 and 2 for p >= 1), while the fine run's
estimate divides by 2^p - 1 and is as wrong as the order is.  Measured on the pendulum (NE, 10 elements,
t_end = 0.1, against Radau IIA at dt = 6.25e-5): generalized-alpha at dt = 4e-3 and 2e-3 has true errors
4.7e-4 and 3.9e-4 relative (not yet second order); the fine-run estimate 1.2e-4 was 3.3x below the truth,
the coarse-run estimate 4.7e-4 within 1 %.  The selection therefore rates the coarse run of each pair.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

NOMINAL_ORDER = {
    "omsh": 2,
    "patsh": 2,
    "ne": 2,
    "ne_ans": 2,
    "cable": 4,
    "cable5": 6,
    "shen": 2,
    "ne3d": 2,
    "omsh3d": 2,
    "ne3d_eas": 2,
}


@dataclass(frozen=True)
class Estimate:
    """An error estimate and what it refers to.

    ``estimated_error`` is absolute (units of the quantity); ``value`` the quantity on the finest mesh (or
    the smallest step); ``extrapolated`` the Richardson value; ``order_source`` is ``"observed"`` or
    ``"nominal"``.
    """

    quantity: str
    kind: str  # "mesh" or "step"
    estimated_error: float
    order: float
    order_source: str
    meshes: tuple[int, ...] = ()
    steps: tuple[float, ...] = ()
    value: tuple[float, ...] = ()
    extrapolated: tuple[float, ...] = ()
    scale: float = 0.0  # the quantity's norm on the finest level, for relative tolerances
    refers_to: float = 0.0  # the mesh (element count) or the step whose error is estimated

    @property
    def relative_error(self) -> float:
        return self.estimated_error / self.scale if self.scale > 0 else math.inf

    def as_dict(self) -> dict:
        return {
            "quantity": self.quantity,
            "kind": self.kind,
            "estimated_error": self.estimated_error,
            "relative_error": self.relative_error,
            "order": self.order,
            "order_source": self.order_source,
            "meshes": list(self.meshes),
            "steps": list(self.steps),
            "value": list(self.value),
            "extrapolated": list(self.extrapolated),
            "refers_to": self.refers_to,
        }


def _norm(v: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(v, axis=-1))) if v.ndim > 1 else float(np.linalg.norm(v))


def observed_order(n: Sequence[float], d12: float, d23: float) -> float | None:
    """The order p with ``d12 / d23 = (h1^p - h2^p) / (h2^p - h3^p)`` for meshes ``n`` (h = 1/n); None if
    the differences do not shrink."""
    if not (d23 > 0 and d12 > d23):
        return None
    h1, h2, h3 = (1.0 / float(k) for k in n)
    target = d12 / d23

    def ratio(p: float) -> float:  # increases with p
        return (h1**p - h2**p) / (h2**p - h3**p)

    lo, hi = 1e-3, 30.0
    if not ratio(lo) < target < ratio(hi):
        return None
    for _ in range(200):  # bisection
        p = 0.5 * (lo + hi)
        lo, hi = (p, hi) if ratio(p) < target else (lo, p)
    p = 0.5 * (lo + hi)
    return p if math.isfinite(p) and p > 0 else None


def richardson(
    meshes: Sequence[int],
    values: Sequence,
    nominal_order: float,
    quantity: str = "tip displacement",
    max_order: float | None = None,
    refers_to: str = "finest",
) -> Estimate:
    """Estimate of the error of the finest of two or three meshes (increasing element counts), or with
    ``refers_to="previous"`` of the one before it, ``|q_2 - q_3| r^p / (r^p - 1)``: the robust rating (as in
    step doubling) when the order is not yet asymptotic, since it depends on p only through a factor
    between 1 and 2.

    ``max_order``: the element's proven asymptotic order; an observed order above it is pre-asymptotic and
    is capped (``order_source`` ``"capped"``).  Measured on the elastica (P L^2/EI = 10) with NE: the
    observed order falls from 2.4 (40/80/160 elements) to 1.92 (320/640/1280), and the selection's uncapped
    estimate at 166 elements was 2.1x below the true error."""
    if len(meshes) != len(values) or not 2 <= len(meshes) <= 3:
        raise ValueError(f"meshes: need two or three meshes with one value each, got {len(meshes)} and {len(values)}")
    if any(b <= a for a, b in zip(meshes, meshes[1:], strict=False)):
        raise ValueError(f"meshes: element counts must increase, got {tuple(meshes)}")
    if not nominal_order > 0:
        raise ValueError(f"nominal_order: must be positive, got {nominal_order}")
    if refers_to not in ("finest", "previous"):
        raise ValueError(f"refers_to: must be 'finest' or 'previous', got {refers_to!r}")
    q = [np.atleast_1d(np.asarray(v, dtype=float)) for v in values]
    d_last = _norm(q[-1] - q[-2])
    p, source = float(nominal_order), "nominal"
    if len(q) == 3:
        po = observed_order(meshes, _norm(q[0] - q[1]), d_last)
        if po is not None and 0.5 <= po <= 2 * nominal_order + 1:
            p, source = po, "observed"
            if max_order is not None and po > max_order:
                p, source = float(max_order), "capped"
    r = meshes[-1] / meshes[-2]
    err = d_last / (r**p - 1.0)
    extrap = q[-1] + (q[-1] - q[-2]) / (r**p - 1.0)
    rated = -2 if refers_to == "previous" else -1
    if refers_to == "previous":
        err *= r**p
    return Estimate(
        quantity,
        "mesh",
        float(err),
        p,
        source,
        meshes=tuple(int(m) for m in meshes),
        value=tuple(float(v) for v in q[rated].ravel()) if q[rated].ndim == 1 else (),
        extrapolated=tuple(float(v) for v in extrap.ravel()) if extrap.ndim == 1 else (),
        scale=_norm(q[rated]),
        refers_to=float(meshes[rated]),
    )


def asymptotic(meshes: Sequence[int], values: Sequence, nominal_order: float, rel: float = 0.25) -> bool:
    """Whether the meshes are in the asymptotic range, so that the three-mesh estimate of the finest can be
    trusted: the observed order of the last three meshes lies within ``rel`` of the element's nominal order,
    or agrees within ``rel`` with that of the three before it (stable across the meshes).

    Measured on the elastica (P L^2/EI = 10) with ``cable5`` against the Green rod: the observed order is
    3.84 from 1, 2, 3 elements and rises to 6.9 from 2, 3, 4; the estimate of 4 elements from 1, 2, 4
    (order 4.0) was 6x above the true error, the rating of 4 elements by its distance from 8 within 10 %."""
    if len(meshes) < 3:
        return False
    q = [np.atleast_1d(np.asarray(v, dtype=float)) for v in values]

    last = observed_order(meshes[-3:], _norm(q[-3] - q[-2]), _norm(q[-2] - q[-1]))
    if last is None:
        return False
    if abs(last - nominal_order) <= rel * nominal_order:
        return True
    if len(meshes) < 4:
        return False
    before = observed_order(meshes[-4:-1], _norm(q[-4] - q[-3]), _norm(q[-3] - q[-2]))
    return before is not None and abs(last - before) <= rel * max(last, before)


def step_doubling(
    coarse,
    fine,
    order: float,
    dt: float,
    quantity: str = "tip history",
    scale: float | None = None,
    refers_to: str = "fine",
) -> Estimate:
    """Error of the run at ``dt / 2`` (``fine``, ``refers_to="fine"``) or of the run at ``dt`` (``coarse``,
    ``refers_to="coarse"``) from the two runs, both sampled at the same times (arrays of shape (n_t, dim) or
    (dim,)); ``refers_to`` of the estimate is that run's step."""
    if not order > 0:
        raise ValueError(f"order: must be positive, got {order}")
    if refers_to not in ("fine", "coarse"):
        raise ValueError(f"refers_to: must be 'fine' or 'coarse', got {refers_to!r}")
    a, b = np.asarray(coarse, dtype=float), np.asarray(fine, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"coarse: shape {a.shape} differs from the fine run's {b.shape}")
    err = _norm(a - b) / (2.0**order - 1.0)
    if refers_to == "coarse":
        err *= 2.0**order
    return Estimate(
        quantity,
        "step",
        float(err),
        float(order),
        "nominal",
        steps=(float(dt), float(dt) / 2),
        scale=_norm(b) if scale is None else float(scale),
        refers_to=float(dt) if refers_to == "coarse" else float(dt) / 2,
    )


def mesh_estimate(
    model, meshes: Sequence[int], quantity: Callable | None = None, name: str = "tip displacement"
) -> Estimate:
    """Richardson estimate of ``quantity(model)`` (default: the static tip displacement) for ``model``
    re-meshed with each element count in ``meshes``."""
    quantity = quantity or static_tip
    values = [quantity(remesh(model, n)) for n in meshes]
    return richardson(meshes, values, NOMINAL_ORDER.get(model.beam.element.name, 2), name)


def remesh(model, n_elements: int):
    """The same model with ``n_elements`` elements (supports and loads sit at fixed X, so they carry over)."""
    from dataclasses import replace

    return replace(model, beam=model.beam.with_elements(n_elements))


def static_tip(model) -> np.ndarray:
    """The tip displacement of the static solution at full load (Newton, halving the load if needed)."""
    from ancf_casadi.solvers.statics import Newton, solve_static

    return np.asarray(solve_static(model, Newton()).tip()["displacement"], dtype=float)


def step_estimate(model, integrator, t_end: float, dt: float, **simulate_kw) -> Estimate:
    """Step-doubling estimate of the tip history of ``simulate(model, integrator, t_end, dt / 2)``."""
    from ancf_casadi.solvers.dynamics import simulate

    coarse = simulate(model, integrator, t_end=t_end, dt=dt, **simulate_kw)
    fine = simulate(model, integrator, t_end=t_end, dt=dt / 2, **simulate_kw)
    a, b = coarse.point_history(), fine.point_history()[::2]
    n = min(len(a), len(b))
    return step_doubling(a[:n], b[:n], integrator.order, dt, scale=float(np.max(np.abs(b - b[0]))))


def solution_estimate(model, quantity: Callable | None = None, name: str = "tip displacement") -> Estimate:
    """The error estimate of ``model`` as meshed (``n`` elements) from the coarser meshes ``n/4`` and ``n/2``
    (or, below 4 elements, from ``n`` against ``2n`` and ``4n``, reported for the finest): what ``result.json``
    reports as ``estimated_error`` for a static solve."""
    n = model.beam.n_elements
    meshes = (n // 4, n // 2, n) if n >= 4 else (n, 2 * n, 4 * n)
    meshes = tuple(sorted(set(meshes)))
    return mesh_estimate(model, meshes, quantity, name)


def limit_load(model, x0=None, method=None, lam_end: float = 1.0) -> float:
    """The load factor of the first limit point on the path of ``model`` from ``x0`` (pseudo-arc-length by
    default): the quantity of interest of a path, for :func:`mesh_estimate`.

    Not offered by the model selection, and no estimate of it is claimed reliable: it is not a basis for
    Richardson: on the snap-through arch (NE, ds = 0.01) it measured 0.22554,
    0.24914, 0.24795, 0.24744 for 5, 10, 20, 40 elements, a non-monotone sequence whose three-mesh estimate
    (6.3e-5 at 20 elements) is ten times below the difference to 40 elements; the located limit point is
    as precise as the arc-length step."""
    from ancf_casadi.solvers.continuation import ArcLength, EventKind, continue_path

    path = continue_path(model, method or ArcLength(ds=0.02), lam_end=lam_end, x0=x0, progress=False)
    for ev in path.events:
        if ev.kind is EventKind.LIMIT_POINT:
            return float(ev.lam)
    raise ValueError(f"model: the path to lam = {lam_end} has no limit point ({path.status.value})")

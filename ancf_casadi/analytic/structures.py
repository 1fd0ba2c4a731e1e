"""Exact references of three classic structure benchmarks, by shooting (no ANCF): Lee's frame, the 215-degree
arch and the 45-degree bend.

* **Lee's frame** (:func:`lee_frame_path`): two legs of ``L = 120`` in joined rigidly at a right angle, hinged
  at both supports (the column from (0, 0) up to the corner (0, L), the beam from the corner to (L, L)), a
  vertical load ``P`` at ``L / 5`` from the corner.  ``E = 7.2e6`` psi, ``A = 6`` in^2, ``I = 2`` in^4: a
  rectangle of 3 in x 2 in (``b h = 6``, ``b h^3 / 12 = 2``), slenderness ``L / sqrt(I / A) = 208``.  The
  reference is the extensible shear-rigid rod (axial force ``EA (|r'| - 1)``); ``shear=True`` adds the shear
  stiffness ``5/6 G A`` with ``G = E / (2 (1 + 0.3))`` (Poisson's ratio 0.3 assumed, the data give none).
  The problem goes back to Lee, Manuel and Rossow (1968).  Published values: Leahu-Aluas, I. and
  Abed-Meraim, F. (2011), "A proposed set of popular limit-point buckling benchmark problems", Structural
  Engineering and Mechanics 38(6), 767-802, doi:10.12989/sem.2011.38.6.767 (open archive: HAL hal-01206153),
  Table 11: first limit point ``P L^2 / EI`` near 18.59, second near -9.51 (dead load); their model is a
  solid (continuum) frame, not a rod.  The extensible rod here gives 18.5567 and -9.4144 (the inextensible
  one 18.5588 and -9.4213): 0.18 % and 1.0 % from the published values.
  What a continuum frame of depth ``h = 2`` in has and the rod has not (:func:`lee_frame_chain`), each
  effect alone on (limit 1, limit 2): shear flexibility (-0.07 %, -0.23 %), a rigid ``h x h`` corner block
  (+0.62 %, -1.30 %), the load on the top surface (-0.28 %, +0.33 %), inextensibility (+0.01 %, +0.07 %);
  all three of the continuum together give 18.604 and -9.303, 0.07 % and 2.2 % from Table 11: the continuum
  features do not explain the 1 % in the second limit point, they widen it.  The second limit point is
  sensitive to where the load sits: 1 in further from the corner moves it by 3.0 % (the first by 0.5 %).
* **The 215-degree arch** (:func:`arch_path`): a circular arch of radius ``R`` over 215 degrees, hinged at the
  left end and clamped at the right, under a vertical (dead) crown load.  DaDeppo, D. A. and Schmidt, R.
  (1975), "Instability of clamped-hinged circular arches subjected to a point load", J. Appl. Mech. 42(4),
  894-896: the inextensible elastica has its limit point at ``P R^2 / EI = 8.97``.  The extensible rod
  approaches it as the slenderness grows; at ``R / r = 500`` its limit load is 8.9725 (see the tests), the
  published value to its digits.
* **Bathe and Bolourchi's 45-degree bend** (:func:`bend45_tip`): Bathe, K.-J. and Bolourchi, S. (1979), "Large
  displacement analysis of three-dimensional beam structures", IJNME 14, 961-986.  A cantilever arc of radius
  100 in over 45 degrees in the X-Y plane (from the origin, tangent to +X, curving towards +Y), square section
  1 in x 1 in, ``E = 1e7`` psi, ``nu = 0`` (``G = E / 2``), torsion constant of the square ``0.1406 a^4``,
  clamped at the origin, tip force along +Z.  Their 8-element displacements at 600 lb, (-13.4, 53.4, -23.5),
  match the rod here component by component as ``(u_y, u_z, u_x)`` (their axes: the curvature direction, the
  force, the root tangent), i.e. the tip at (47.2, 15.9, 53.4) (:data:`BEND45_PUBLISHED`).  Elements without
  a warping field have the torsional stiffness ``G I_p = G a^4 / 6``; with it the rod's tip at 600 lb moves
  from (46.89, 15.56, 53.60) to (47.15, 15.69, 53.47).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ancf_casadi.analytic.arclength import PathOptions, SmallPath, solve_point, trace
from ancf_casadi.analytic.chain import ChainGraphs, Junction, PlanarChain, Support, chain_graphs
from ancf_casadi.analytic.rod import Rod, solve_rod

LEE_LENGTH, LEE_E, LEE_AREA, LEE_INERTIA = 120.0, 7.2e6, 6.0, 2.0
LEE_SECTION = (3.0, 2.0)  # width, depth (in): the rectangle with A = 6, I = 2
LEE_NU = 0.3  # assumed for the optional shear stiffness
LEE_BLOCK_STIFFNESS = 300.0  # EA and EI of the corner block over the legs' (a block 1e4 times stiffer: 2e-5 closer)
LEE_TABLE11_LIMITS = (18.59, -9.51)  # P L^2 / EI, Leahu-Aluas & Abed-Meraim (2011), Table 11
ARCH_ANGLE = math.radians(215.0)
ARCH_LIMIT_DADEPPO = 8.97  # P R^2 / EI, DaDeppo & Schmidt (1975), inextensible
BEND45_RADIUS, BEND45_SIDE, BEND45_E = 100.0, 1.0, 1e7
BEND45_LOADS = (300.0, 450.0, 600.0)
BEND45_TORSION = 0.1406  # J / a^4 of a square section
# tip position (in) at 600 lb in the axes above: the reference tip (70.71, 29.29, 0) plus the displacements
BEND45_PUBLISHED = {"bathe_bolourchi_1979_8_elements": (47.2, 15.9, 53.4)}


@dataclass(frozen=True)
class StructurePath:
    """An equilibrium path: load factor, displacements of the monitored point over the length scale (``u``
    horizontal, ``v`` downward), stability (see :mod:`.arclength`), the refined limit points (rows
    ``(load, u, v)`` in path order) and the graphs and points that give every shape."""

    load: np.ndarray
    u: np.ndarray
    v: np.ndarray
    stable: np.ndarray
    limits: np.ndarray
    graphs: ChainGraphs
    path: SmallPath
    station: int
    reference_point: np.ndarray
    length_scale: float

    def shape(self, i: int) -> np.ndarray:
        """Centreline (stations, 3) at path point i."""
        return np.asarray(self.graphs.shape(self.path.y[i])).T

    def displacement(self, y: np.ndarray) -> tuple[float, float]:
        pos = np.asarray(self.graphs.shape(y))[:2, self.station]
        d = (pos - self.reference_point) / self.length_scale
        return float(d[0]), float(-d[1])


def _path(chain: PlanarChain, junction: int, options: PathOptions, stop_v: float | None) -> StructurePath:
    graphs = chain_graphs(chain)
    station = graphs.junction_stations[junction]
    ref = chain.reference()[0][junction + 1]
    Lc = chain.length_scale

    def v_of(y):
        return -(float(graphs.shape(y)[1, station]) - ref[1]) / Lc

    y0 = solve_point(graphs.residual, np.zeros(4))
    p = trace(graphs.residual, y0, options, stop=None if stop_v is None else (lambda y: v_of(y) > stop_v))
    out = StructurePath(
        load=p.lam, u=np.empty(0), v=np.empty(0), stable=p.stable, limits=np.empty((0, 3)), graphs=graphs, path=p,
        station=station, reference_point=np.asarray(ref), length_scale=Lc,
    )  # fmt: skip
    uv = np.array([out.displacement(y) for y in p.y])
    lim = np.array([[y[-1], *out.displacement(y)] for y in p.limits]).reshape(-1, 3)
    return StructurePath(**{**out.__dict__, "u": uv[:, 0], "v": uv[:, 1], "limits": lim})


LEE_CORNERS = ("centreline", "rigid_block")


def lee_frame_chain(
    follower: bool = False,
    shear: bool = False,
    steps: int = 400,
    corner: str = "centreline",
    load_on_top: bool = False,
    inextensible: bool = False,
    load_at: float | None = None,
) -> PlanarChain:
    """Lee's frame as a chain: column, corner, beam to the load point, load, rest of the beam.

    The centreline frame (the defaults) is the rod of the benchmark's data.  The options add, one by one,
    what a continuum model of the frame (a 3 in wide, ``h = 2`` in deep solid) has and the centreline rod has
    not, each fixed by the section depth alone:

    * ``corner="rigid_block"``: where the legs overlap, the ``h x h`` block at the corner is (nearly) rigid;
      each leg is flexible up to ``h / 2`` from the corner's centre, then a segment ``LEE_BLOCK_STIFFNESS``
      times stiffer (EA and EI) reaches the corner.  The load stays ``L / 5`` from the corner's centre.
    * ``load_on_top``: the load acts on the beam's top surface, ``h / 2`` above the centreline, on a fibre
      that turns with the section (:class:`~.chain.Junction` ``offset``).
    * ``inextensible``: ``EA`` times 1e4 (the axial strain falls by 1e4).
    * ``shear`` (with ``LEE_NU``): the shear stiffness ``5/6 G A``.

    ``load_at``: the load's distance from the corner's centre along the beam (default ``L / 5``), for
    sensitivity studies.
    """
    if corner not in LEE_CORNERS:
        raise ValueError(f"corner: must be one of {', '.join(LEE_CORNERS)}, got {corner!r}")
    L, E = LEE_LENGTH, LEE_E
    half = LEE_SECTION[1] / 2
    a = L / 5 if load_at is None else load_at
    if not (isinstance(a, (int, float)) and math.isfinite(a) and half < a < L):
        raise ValueError(f"load_at: must lie between h / 2 = {half} and L = {L}, got {load_at!r}")
    GA = 5 / 6 * E / (2 * (1 + LEE_NU)) * LEE_AREA if shear else None
    EA = E * LEE_AREA * (1e4 if inextensible else 1.0)

    def seg(length, factor=1.0):
        return Rod(length, EA=EA * factor, EI_z=E * LEE_INERTIA * factor, GA=None if GA is None else GA * factor)

    load = Junction(load=(0.0, -1.0), follower=follower, offset=(0.0, half if load_on_top else 0.0))
    turn = Junction(angle=-math.pi / 2)
    segments: tuple[Rod, ...]
    junctions: tuple[Junction, ...]
    if corner == "rigid_block":
        block = seg(half, LEE_BLOCK_STIFFNESS)
        segments = (seg(L - half), block, block, seg(a - half), seg(L - a))
        junctions = (Junction(), turn, Junction(), load)
    else:
        segments, junctions = (seg(L), seg(a), seg(L - a)), (turn, load)
    return PlanarChain(
        segments=segments,
        junctions=junctions,
        start_support=Support.HINGE,
        end_support=Support.HINGE,
        length_scale=L,
        stiffness_scale=E * LEE_INERTIA,
        start_angle=math.pi / 2,
        steps=steps,
    )


def lee_frame_path(
    follower: bool = False,
    shear: bool = False,
    steps: int = 400,
    options: PathOptions | None = None,
    corner: str = "centreline",
    load_on_top: bool = False,
    inextensible: bool = False,
    load_at: float | None = None,
) -> StructurePath:
    """The path of Lee's frame from zero load through both limit points until ``P L^2 / EI`` exceeds 25 (40
    for the follower load, whose limit points are near 35.4 and -13.9); ``u``, ``v``: horizontal and downward
    displacement of the load point (on the centreline) over L.  ``corner``, ``load_on_top``,
    ``inextensible`` and ``load_at``: see :func:`lee_frame_chain`."""
    top = 40.0 if follower else 25.0
    opt = options or PathOptions(ds=0.05, ds_max=0.5, lam_min=-top, lam_max=top)
    chain = lee_frame_chain(follower, shear, steps, corner, load_on_top, inextensible, load_at)
    return _path(chain, len(chain.junctions) - 1, opt, None)


def arch_chain(radius: float = 100.0, slenderness: float = 500.0, steps: int = 400) -> PlanarChain:
    """The 215-degree arch (centre at the origin, crown at (0, R)), hinged at the left end, clamped at the
    right, crown load downwards; a solid square section of radius of gyration ``r = R / slenderness``
    (``EA / EI = 1 / r^2``; E = 1, only the ratios matter)."""
    if not (isinstance(slenderness, (int, float)) and slenderness > 0 and math.isfinite(slenderness)):
        raise ValueError(f"slenderness: must be a positive number, got {slenderness!r}")
    R = float(radius)
    r = R / slenderness
    EI = 1.0
    half = ARCH_ANGLE / 2
    seg = Rod(R * half, EA=EI / r**2, EI_z=EI, curvature=(0.0, 0.0, -1.0 / R))
    start = (R * math.cos(math.pi / 2 + half), R * math.sin(math.pi / 2 + half))
    return PlanarChain(
        segments=(seg, seg),
        junctions=(Junction(load=(0.0, -1.0)),),
        start_support=Support.HINGE,
        end_support=Support.CLAMP,
        length_scale=R,
        stiffness_scale=EI,
        start=start,
        start_angle=half,
        steps=steps,
    )


def arch_path(
    radius: float = 100.0,
    slenderness: float = 500.0,
    steps: int = 400,
    v_end: float = 1.5,
    options: PathOptions | None = None,
) -> StructurePath:
    """The arch's path through its limit point until the crown has moved down by ``v_end`` R; ``u``, ``v``:
    horizontal and downward crown displacement over R, load ``P R^2 / EI``."""
    opt = options or PathOptions(ds=0.05, ds_max=0.3, lam_min=-30.0, lam_max=30.0)
    return _path(arch_chain(radius, slenderness, steps), 0, opt, v_end)


def bend45_rod(shear: bool = False) -> Rod:
    """The bend as a :class:`Rod` (arc of radius 100 in over 45 degrees from the origin, tangent to +X, in the
    X-Y plane towards +Y); ``shear=True`` adds ``GA = 5/6 G A`` (otherwise shear-rigid)."""
    E, a = BEND45_E, BEND45_SIDE
    G = E / 2
    return Rod.arc(
        BEND45_RADIUS,
        math.pi / 4,
        EA=E * a * a,
        EI_z=E * a**4 / 12,
        EI_y=E * a**4 / 12,
        GJ=G * BEND45_TORSION * a**4,
        GA=5 / 6 * G * a * a if shear else None,
    )


def bend45_tip(load: float, shear: bool = False, steps: int = 400) -> np.ndarray:
    """Tip position (in) of the 45-degree bend under the tip force ``load`` (lb) along +Z (the published values
    are in the module documentation)."""
    if not (isinstance(load, (int, float)) and math.isfinite(load)):
        raise ValueError(f"load: must be a finite number, got {load!r}")
    return solve_rod(bend45_rod(shear), force=(0.0, 0.0, float(load)), steps=steps).tip

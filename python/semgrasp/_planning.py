"""Planning, simulation and analysis: `plan`, `simulate`, `analyze` and their results."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._common import PathLike, _jsonable, _paths
from ._model import Hand, Object
from ._native import SemgraspError


@dataclass(frozen=True)
class Grasp:
    """A planned grasp (the plan JSON's grasp, contacts as arrays): the palm pose and DOFs
    where the fingers touch, contacts (points on the object, normals into it, the touching
    links), ε and its upper bound, the gravity its grip holds against (m/s², object frame; a
    resting pose's for a grasp planned for one), grip forces (N) and joint torques τ, the
    impedance references θ_ref, and the stable planes it is feasible on. ``half`` is the half
    of the middle plane a bimanual grasp holds (``"positive"``, ``"negative"``), else ``None``."""

    hand: str
    side: str
    half: Optional[str]
    preshape: str
    palm_pose: np.ndarray
    start_palm_pose: np.ndarray
    start_dofs: np.ndarray
    approach: np.ndarray
    dofs: np.ndarray
    contact_points: np.ndarray
    contact_normals: np.ndarray
    contact_links: List[str]
    epsilon: float
    epsilon_upper: float
    volume: float
    gravity: np.ndarray
    forces: np.ndarray
    resisted_force: float
    resisted_torque: float
    planned_disturbance: float
    torques: np.ndarray
    theta_ref: np.ndarray
    stable_planes: List[int]
    regrasp_pairs: List[Tuple[int, int]]
    bimanual_pairs: List[int]
    rest: Optional[Tuple[int, float]]


@dataclass(frozen=True)
class Plan:
    """A planner run: counts, timings, statistics (``stats``, with ``per_plane`` under
    ``stable_planes=True``), the effective stable planes and the kept grasps, best first."""

    object: str
    source: str
    units: str
    hands: List[str]
    candidates: int
    force_closure: int
    seconds: float
    threads: int
    torque_radius: float
    friction: np.ndarray
    mass: float
    gravity: np.ndarray
    seed: int
    cancelled: bool
    stats: Dict[str, Any]
    stable_planes: List[Dict[str, Any]]
    grasps: List[Grasp] = field(default_factory=list)


# The planner's options: `plan`'s keywords that `semgrasp plan` takes as options.
PLANNER_OPTIONS = ("candidates", "max_grasps", "preshapes", "rolls", "standoff", "friction", "min_epsilon",
                   "mass", "disturbance", "cone_margin", "min_planned", "rank", "gravity", "seed", "stable_planes",
                   "bimanual", "middle_plane")


def planner_options(**options: Any) -> Dict[str, Any]:
    """The native planner's options from :func:`plan`'s planner keywords (absent or ``None``:
    the CLI's default); an unknown keyword is an error."""
    unknown = sorted(set(options) - set(PLANNER_OPTIONS))
    if unknown:
        raise SemgraspError(f"unknown planner options: {', '.join(unknown)}")
    o = {k: options.get(k) for k in PLANNER_OPTIONS}
    preshapes, gravity = o.pop("preshapes"), o.pop("gravity")
    bimanual, middle_plane = o.pop("bimanual"), o.pop("middle_plane")
    o["preshapes"] = None if preshapes is None else list(preshapes)
    o["gravity"] = None if gravity is None else [float(g) for g in gravity]
    o["stable_planes"] = bool(o["stable_planes"])
    o["bimanual"] = (middle_plane or 0) if bimanual else None
    return o


def plan(
    object: Object,
    hand: Union[str, Hand] = "sah",
    *,
    side: str = "right",
    candidates: Optional[int] = None,
    max_grasps: Optional[int] = None,
    preshapes: Optional[Sequence[str]] = None,
    rolls: Optional[int] = None,
    standoff: Optional[float] = None,
    friction: Optional[float] = None,
    min_epsilon: Optional[float] = None,
    mass: Optional[float] = None,
    disturbance: Optional[float] = None,
    cone_margin: Optional[float] = None,
    min_planned: Optional[float] = None,
    rank: Optional[str] = None,
    gravity: Optional[Sequence[float]] = None,
    seed: Optional[int] = None,
    stable_planes: bool = False,
    bimanual: bool = False,
    middle_plane: int = 0,
    annotations: Optional[PathLike] = None,
    threads: Optional[int] = None,
    hand_path: Sequence[PathLike] = (),
) -> Plan:
    """Plans grasps on ``object`` as ``semgrasp plan`` does, option for option (``None``: the
    CLI's default); the same seed gives the same grasps as ``semgrasp plan --json``.

    ``hand`` is a family (``"sah"`` → ``sah_right`` / ``sah_left`` by ``side``: ``"right"``,
    ``"left"``, ``"both"``), a built-in hand, a path, or a :class:`Hand`. ``annotations`` is
    the teacher's annotation file. ``threads`` defaults to every core.
    """
    options = planner_options(
        candidates=candidates, max_grasps=max_grasps, preshapes=preshapes, rolls=rolls, standoff=standoff,
        friction=friction, min_epsilon=min_epsilon, mass=mass, disturbance=disturbance,
        cone_margin=cone_margin, min_planned=min_planned, rank=rank, gravity=gravity, seed=seed,
        stable_planes=stable_planes, bimanual=bimanual, middle_plane=middle_plane,
    )
    native_hand = hand._native if isinstance(hand, Hand) else os.fspath(hand)
    d = _native.plan(
        object._native,
        native_hand,
        side,
        options,
        annotations=None if annotations is None else os.fspath(annotations),
        threads=threads,
        hand_path=_paths(hand_path),
    )
    d["grasps"] = [Grasp(**g) for g in d["grasps"]]
    return Plan(**d)


@dataclass(frozen=True)
class Simulation:
    """One simulated grasp (``semgrasp simulate --json``): the final palm pose and DOFs, every
    link's pose, contacts (points, normals into the object, links, fingers, gaps), obstacle
    and finger contacts, and the failure reason, if any."""

    hand: str
    object: str
    palm_pose: np.ndarray
    dofs: np.ndarray
    link_poses: np.ndarray
    contact_points: np.ndarray
    contact_normals: np.ndarray
    contact_links: List[str]
    contact_fingers: List[Optional[str]]
    contact_distances: np.ndarray
    obstacle_contacts: List[str]
    finger_contacts: List[Tuple[str, str]]
    failure: Optional[str]
    toc_queries: int
    iterations: int
    iterations_per_query: float
    seconds: float


def simulate(
    object: Object,
    hand: Hand,
    *,
    palm_pose: Optional[Any] = None,
    preshape: Optional[str] = None,
    dofs: Optional[Any] = None,
    approach: Optional[Sequence[float]] = None,
    threshold: Optional[float] = None,
) -> Simulation:
    """Approaches and closes one grasp as ``semgrasp simulate`` does: ``palm_pose`` a 4×4
    pose in the object frame (default: approach along +x from 5 cm outside the object's
    bounding sphere), ``preshape`` by name or ``dofs`` (default: ``power``, else the first),
    ``approach`` a direction (default: the hand's), ``threshold`` the contact gap (m)."""
    d = _native.simulate(
        object._native,
        hand._native,
        palm_pose=None if palm_pose is None else np.asarray(palm_pose, dtype=np.float64),
        preshape=preshape,
        dofs=None if dofs is None else np.asarray(dofs, dtype=np.float64),
        approach=None if approach is None else np.asarray(approach, dtype=np.float64),
        threshold=threshold,
    )
    return Simulation(**d)


@dataclass(frozen=True)
class Analysis:
    """A grasp's evaluation (``semgrasp analyze --json``)."""

    epsilon: float
    epsilon_upper: float
    volume: float
    force_closure: bool
    closure_margin: Optional[float]
    torque_radius: float
    objective: str
    status: str
    forces: np.ndarray
    torsional_moments: np.ndarray
    seconds: float


def analyze(
    contact_points: Any,
    contact_normals: Any,
    *,
    center_of_mass: Any,
    friction: float,
    mass: float,
    torque_radius: Optional[float] = None,
    mesh: Optional[PathLike] = None,
    **fields: Any,
) -> Analysis:
    """Evaluates a grasp given as contacts (``semgrasp analyze``): ε, its exact-cone upper
    bound, the wrench-hull volume, force closure and the optimal contact forces for the weight.
    Further keywords are the analyze JSON's fields (``cone_edges``, ``contact_model``,
    ``torsional_friction``, ``gravity``, ``min_normal_force``, ``disturbance``, ``objective``)."""
    points = np.asarray(contact_points, dtype=np.float64)
    normals = np.asarray(contact_normals, dtype=np.float64)
    if points.ndim != 2 or points.shape[1:] != (3,) or normals.shape != points.shape:
        raise SemgraspError(
            f"contact_points and contact_normals must both be (n, 3) arrays, not {points.shape} and {normals.shape}"
        )
    inp: Dict[str, Any] = {
        "center_of_mass": center_of_mass,
        "friction": friction,
        "mass": mass,
        "contacts": [{"point": p, "normal": n} for p, n in zip(points.tolist(), normals.tolist())],
        **fields,
    }
    if torque_radius is not None:
        inp["torque_radius"] = torque_radius
    if mesh is not None:
        inp["mesh"] = os.path.abspath(os.fspath(mesh))
    text = json.dumps(_jsonable(inp), allow_nan=True)
    d = json.loads(_native.analyze_json(text))
    d["forces"] = np.asarray(d["forces"], dtype=np.float64).reshape(-1, 3)
    d["torsional_moments"] = np.asarray(d["torsional_moments"], dtype=np.float64)
    return Analysis(**d)

"""Objects and hands: `Object`, `StablePlane`, `MiddlePlane`, `Hand`, `Dof`."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import _native
from ._common import PathLike, _paths


@dataclass(frozen=True)
class StablePlane:
    """A plane the object rests on: ``normal`` points from the object to the table."""

    kind: str
    normal: np.ndarray
    point: np.ndarray
    probability: float
    margin: float
    axis: Optional[np.ndarray]
    members: int


@dataclass(frozen=True)
class MiddlePlane:
    """A middle plane of the object's oriented bounding box."""

    point: np.ndarray
    normal: np.ndarray


class Object:
    """An object model: a cleaned mesh in metres and its physical properties.

    Load one with :meth:`Object.load`. Arrays: ``vertices`` (n, 3), ``triangles`` (m, 3)
    ``uint32``, ``center_of_mass`` (3,), ``inertia`` (3, 3) about the centre of mass,
    ``hull_vertices`` / ``hull_triangles``; ``stable_planes`` most probable first.
    """

    def __init__(self, native: "_native.Object") -> None:
        self._native = native
        p = native.properties()
        self.name: str = p["name"]
        self.source: str = p["source"]
        self.units: str = p["units"]
        self.vertices: np.ndarray = p["vertices"]
        self.triangles: np.ndarray = p["triangles"]
        self.watertight: bool = p["watertight"]
        self.volume: Optional[float] = p["volume"]
        self.mass_volume: float = p["mass_volume"]
        self.hull_volume: float = p["hull_volume"]
        self.mass: float = p["mass"]
        self.mass_method: str = p["mass_method"]
        self.mass_body: str = p["mass_body"]
        self.material: Optional[str] = p["material"]
        self.center_of_mass: np.ndarray = p["center_of_mass"]
        self.inertia: np.ndarray = p["inertia"]
        self.torque_radius: float = p["torque_radius"]
        self.hull_vertices: np.ndarray = p["hull_vertices"]
        self.hull_triangles: np.ndarray = p["hull_triangles"]
        self.stable_planes: List[StablePlane] = [StablePlane(**s) for s in p["stable_planes"]]
        self.bounding_box: Dict[str, np.ndarray] = p["bounding_box"]
        self.middle_planes: List[MiddlePlane] = [MiddlePlane(**m) for m in p["middle_planes"]]
        self.warnings: List[str] = p["warnings"]

    @classmethod
    def load(
        cls,
        path: Optional[PathLike] = None,
        *,
        mass: Optional[float] = None,
        units: Optional[str] = None,
        density: Optional[float] = None,
        material: Optional[str] = None,
    ) -> "Object":
        """Loads a mesh file (OBJ, PLY, STL, Inventor ``.iv``, GraspIt! XML); ``None`` is the
        embedded default mug. ``mass`` in kg (default: the file's, else the material's),
        ``units`` ``"m"``, ``"cm"`` or ``"mm"`` (default: detected), ``material`` a name of
        the material table (``"cardboard"``, ``"plastic-shell"``, ...: how the mass is spread,
        solid or shell; default the file's, else ``"filled"``), ``density`` in kg/m³ (a solid of
        that density instead)."""
        p = None if path is None else os.fspath(path)
        return cls(
            _native.Object.load(p, mass=mass, units=units, density=density, material=material)
        )

    def __repr__(self) -> str:
        return (
            f"Object({self.name!r}, {len(self.vertices)} vertices, mass {self.mass:.4g} kg, "
            f"{len(self.stable_planes)} stable planes)"
        )


@dataclass(frozen=True)
class Dof:
    """An actuated degree of freedom: limits, closing velocity (its sign is the closing
    direction), impedance stiffness K and the effort limit where the description gives one."""

    name: str
    lower: float
    upper: float
    closing_velocity: float
    stiffness: float
    effort: Optional[float]


class Hand:
    """A robot hand: a built-in name (:func:`builtin_hands`) or a ``.json`` sidecar, ``.urdf``
    or GraspIt! ``.xml`` path, with its descriptions found on ``hand_path`` and then
    ``$SEMGRASP_HANDS``."""

    def __init__(self, native: "_native.Hand") -> None:
        self._native = native
        i = native.info()
        self.name: str = i["name"]
        self.side: str = i["side"]
        self.source: str = i["source"]
        self.root: str = i["root"]
        self.dofs: List[Dof] = [Dof(**d) for d in i["dofs"]]
        self.links: List[str] = i["links"]
        self.joints: List[Dict[str, Any]] = i["joints"]
        self.fingers: List[Dict[str, Any]] = i["fingers"]
        self.preshapes: Dict[str, np.ndarray] = i["preshapes"]
        self.palm_pose: np.ndarray = i["palm_pose"]
        self.approach: np.ndarray = i["approach"]
        self.palm_center: np.ndarray = i["palm_center"]
        self.material: str = i["material"]
        self.derived: List[str] = i["derived"]

    @classmethod
    def load(cls, name_or_path: PathLike, *, hand_path: Sequence[PathLike] = ()) -> "Hand":
        """Loads a hand by built-in name or path."""
        return cls(_native.Hand.load(os.fspath(name_or_path), hand_path=_paths(hand_path)))

    @property
    def dof_names(self) -> List[str]:
        """The DOFs' names, in DOF order."""
        return [d.name for d in self.dofs]

    def fk(self, dofs: Any, palm_pose: Optional[Any] = None) -> np.ndarray:
        """Every link's 4×4 pose, shape (links, 4, 4), in ``links`` order, for DOF values
        ``dofs``: in the hand's root frame, or in the object frame given a grasp's
        ``palm_pose``."""
        return self._native.fk(np.asarray(dofs, dtype=np.float64),
                               None if palm_pose is None else np.asarray(palm_pose, dtype=np.float64))

    def link_poses(self, dofs: Any, palm_pose: Optional[Any] = None) -> Dict[str, np.ndarray]:
        """:meth:`fk` as a dict by link name."""
        return dict(zip(self.links, self.fk(dofs, palm_pose)))

    def __repr__(self) -> str:
        return f"Hand({self.name!r}, {len(self.dofs)} DOFs, {len(self.links)} links)"


def builtin_hands() -> List[str]:
    """The built-in hands' names (``semgrasp hand list``)."""
    return _native.builtin_hands()

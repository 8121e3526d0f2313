"""The robot's side: `Store`, `Answer`, `QueryResult`."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._common import PathLike, _jsonable


@dataclass(frozen=True)
class Answer:
    """A stored grasp that answers the robot's query, in the world frame: the palm pose,
    the start pose, approach, DOFs and the grip solved under world gravity. ``half`` is the
    half of the middle plane a grasp of a bimanual run holds (``"positive"``,
    ``"negative"``), else ``None``."""

    rank: int
    hand: str
    side: str
    half: Optional[str]
    preshape: str
    epsilon: float
    palm_pose: np.ndarray
    start_palm_pose: np.ndarray
    approach: np.ndarray
    dofs: np.ndarray
    start_dofs: np.ndarray
    theta_ref: np.ndarray
    torques: np.ndarray
    forces: np.ndarray
    resisted_force: float
    resisted_torque: float


@dataclass(frozen=True)
class QueryResult:
    """The answers best first, how many grasps were stored, the phases' times and, with
    ``explain=True``, why each other grasp was turned down."""

    object: str
    stored: int
    grasps: List[Answer]
    phases_ms: Dict[str, float]
    rejected: Optional[List[Dict[str, Any]]] = None


_ARRAYS = ("palm_pose", "start_palm_pose", "approach", "dofs", "start_dofs", "theta_ref", "torques", "forces")


class Store:
    """An object database (``semgrasp db``), opened read-only: the robot's side."""

    def __init__(self, native: "_native.Store") -> None:
        self._native = native

    @classmethod
    def open(cls, path: PathLike) -> "Store":
        """Opens the database at ``path`` read-only."""
        return cls(_native.Store.open(os.fspath(path)))

    @property
    def path(self) -> str:
        return os.fspath(self._native.path)

    def objects(self) -> List[str]:
        """The objects' names."""
        return self._native.objects()

    def query(
        self,
        object: str,
        pose: Union[str, Any],
        *,
        obstacles: Sequence[Dict[str, Any]] = (),
        task: Optional[str] = None,
        tasks: Optional[Sequence[Dict[str, Any]]] = None,
        avoid_tags: Sequence[str] = (),
        hand: Optional[str] = None,
        side: Optional[str] = None,
        limit: int = 10,
        validated: bool = False,
        place: Optional[Union[str, Any]] = None,
        regrasp: Optional[Tuple[int, int]] = None,
        no_table: bool = False,
        explain: bool = False,
    ) -> QueryResult:
        """The robot's question (``semgrasp query``): ``pose`` is ``"stable:K[:YAW]@X,Y,Z"``
        (resting on stable plane K, on a table at height Z) or a 4×4 object → world matrix;
        ``obstacles`` the scene file's entries (``{"name", "shape", "pose"}``); ``tasks`` a
        task file's entries, used instead of the database's."""

        def pose_text(p: Union[str, Any]) -> str:
            return p if isinstance(p, str) else json.dumps(np.asarray(p, dtype=np.float64).tolist())

        text = self._native.query_json(
            object,
            pose_text(pose),
            json.dumps(_jsonable({"obstacles": list(obstacles)})),
            task=task,
            tasks=None if tasks is None else json.dumps(_jsonable({"tasks": list(tasks)})),
            avoid_tags=list(avoid_tags),
            hand=hand,
            side=side,
            limit=limit,
            validated=validated,
            place=None if place is None else pose_text(place),
            regrasp=None if regrasp is None else tuple(regrasp),
            no_table=no_table,
            explain=explain,
        )
        d = json.loads(text)
        answers = []
        for a in d["grasps"]:
            for k in _ARRAYS:
                a[k] = np.asarray(a[k], dtype=np.float64)
            answers.append(Answer(**a))
        d["grasps"] = answers
        return QueryResult(**d)

    def __repr__(self) -> str:
        return f"Store({self.path!r})"

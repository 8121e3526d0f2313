"""Type stubs of the native module (Rust, PyO3). Use the typed wrappers in `semgrasp`."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

__version__: str

class SemgraspError(ValueError):
    """Bad input (a file, an option, a database) with the CLI's message."""

class Object:
    @staticmethod
    def load(
        path: Optional[Union[str, PathLike[str]]] = None,
        mass: Optional[float] = None,
        units: Optional[str] = None,
        density: Optional[float] = None,
        texture: bool = False,
        material: Optional[str] = None,
    ) -> Object: ...
    @property
    def name(self) -> str: ...
    def properties(self) -> Dict[str, Any]: ...

class Hand:
    @staticmethod
    def load(name_or_path: str, hand_path: Sequence[Union[str, PathLike[str]]] = ...) -> Hand: ...
    @property
    def name(self) -> str: ...
    def info(self) -> Dict[str, Any]: ...
    def fk(self, dofs: np.ndarray, palm_pose: Optional[np.ndarray] = None) -> np.ndarray: ...

class Store:
    @staticmethod
    def open(path: Union[str, PathLike[str]]) -> Store: ...
    @property
    def path(self) -> str: ...
    def objects(self) -> List[str]: ...
    def query_json(
        self,
        object: str,
        pose: str,
        scene: str,
        task: Optional[str] = None,
        tasks: Optional[str] = None,
        avoid_tags: Sequence[str] = ...,
        hand: Optional[str] = None,
        side: Optional[str] = None,
        limit: int = 10,
        validated: bool = False,
        place: Optional[str] = None,
        regrasp: Optional[Tuple[int, int]] = None,
        no_table: bool = False,
        explain: bool = False,
    ) -> str: ...

def plan(
    object: Object,
    hand: Union[str, Hand],
    side: str,
    options: Dict[str, Any],
    annotations: Optional[str] = None,
    threads: Optional[int] = None,
    hand_path: Sequence[Union[str, PathLike[str]]] = ...,
) -> Dict[str, Any]: ...
def simulate(
    object: Object,
    hand: Hand,
    palm_pose: Optional[np.ndarray] = None,
    preshape: Optional[str] = None,
    dofs: Optional[np.ndarray] = None,
    approach: Optional[np.ndarray] = None,
    threshold: Optional[float] = None,
) -> Dict[str, Any]: ...
def analyze_json(input: str, dir: Union[str, PathLike[str]] = ...) -> str: ...
def builtin_hands() -> List[str]: ...
def dataset_task(
    shard: Union[str, PathLike[str]],
    mesh: Union[str, PathLike[str]],
    name: str,
    hand: str,
    side: str,
    options: Dict[str, Any],
    mass: Optional[float] = None,
    material: Optional[str] = None,
    threads: Optional[int] = None,
    hand_path: Sequence[Union[str, PathLike[str]]] = ...,
) -> Dict[str, Any]: ...
def merge(shards: Sequence[Union[str, PathLike[str]]], out: Union[str, PathLike[str]]) -> Dict[str, Any]: ...

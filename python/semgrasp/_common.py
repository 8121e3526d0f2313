"""Shared helpers of the wrappers: path lists and JSON-ready values."""

from __future__ import annotations

import os
from typing import Any, List, Sequence, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]


def _paths(paths: Sequence[PathLike]) -> List[str]:
    return [os.fspath(p) for p in paths]


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, os.PathLike):
        return os.fspath(v)
    return v

"""semgrasp from Python: semantic object modeling and automatic grasp planning.

The classes and functions here wrap the native module ``semgrasp._native`` (Rust, PyO3), which
calls semgrasp's core and store crates directly, not the command line. Results follow
``docs/conventions.md`` (metres, kg, object frame, 4×4 row-major poses, normals into the
object) and carry the field names of the CLI's JSON (``docs/cli.md``); arrays are NumPy
``float64``.

Long calls (``Object.load``, ``plan``, ``simulate``, ``analyze``, ``Store.query``) release the
GIL and stop on Ctrl-C with ``KeyboardInterrupt``. Bad input raises :class:`SemgraspError`
(a ``ValueError``) with the message the CLI prints.

>>> import semgrasp
>>> mug = semgrasp.Object.load()                      # the embedded default mug
>>> p = semgrasp.plan(mug, "sah", candidates=200, seed=3)
>>> p.grasps[0].theta_ref                             # doctest: +SKIP
"""

from __future__ import annotations

from . import _native
from ._model import Dof, Hand, MiddlePlane, Object, StablePlane, builtin_hands
from ._native import SemgraspError
from ._planning import Analysis, Grasp, Plan, Simulation, analyze, plan, simulate
from ._store import Answer, QueryResult, Store

__all__ = [
    "SemgraspError",
    "Object",
    "StablePlane",
    "MiddlePlane",
    "Hand",
    "Dof",
    "Grasp",
    "Plan",
    "Simulation",
    "Analysis",
    "Store",
    "Answer",
    "QueryResult",
    "plan",
    "simulate",
    "analyze",
    "builtin_hands",
    "__version__",
]

__version__: str = _native.__version__

"""Dataset-scale planning on Ray: one task per (object, hand), each planning into its own
database shard, then one merged database per hand.

>>> from semgrasp.batch import plan_dataset
>>> dbs = plan_dataset(["scans/a.obj", "scans/b.obj"], ["sah_right", "franka_hand"], "out",
...                    candidates=2000, seed=3)                       # doctest: +SKIP
>>> dbs["sah_right"]                                                  # doctest: +SKIP
'out/sah_right.db'

Each task does what ``semgrasp db add`` and ``semgrasp plan --db`` do for one object, in a shard
``out/shards/HAND/NAME.db``, so its run carries the same fingerprint as the CLI's; a shard
whose run is current is not planned again. A task writes ``NAME.running`` (its process id) while
it works and ``NAME.done`` when its shard is complete; a finished shard is skipped by the
driver, so a driver that was killed resumes where it stopped, and Ray retries a task whose
worker died (``max_retries``). When every shard is done, the shards of each hand are merged, in
the order the objects were given, into ``out/HAND.db`` (``semgrasp db merge``: atomic and
integrity-checked): the database a sequential ``semgrasp plan --db --all --hand HAND`` makes.
A hand keeps its own database because an object has one current run per database.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _native
from ._planning import planner_options

__all__ = ["ObjectSpec", "plan_dataset", "default_name"]

GENERIC_STEMS = ("textured", "model", "mesh", "nontextured", "google_16k")


def default_name(path: Union[str, os.PathLike]) -> str:
    """The name ``semgrasp db add`` gives a file: its stem, or its folder's name for
    ``textured.obj`` and the like."""
    p = Path(path)
    return p.parent.name if p.stem in GENERIC_STEMS and p.parent.name else p.stem


@dataclass(frozen=True)
class ObjectSpec:
    """An object of a dataset: its file, name, and optionally mass (kg) and material."""

    path: str
    name: str
    mass: Optional[float] = None
    material: Optional[str] = None


def _spec(o: Any) -> ObjectSpec:
    if isinstance(o, ObjectSpec):
        return o
    if isinstance(o, dict):
        path = os.fspath(o["path"])
        return ObjectSpec(path, o.get("name") or default_name(path), o.get("mass"), o.get("material"))
    path = os.fspath(o)
    return ObjectSpec(path, default_name(path))


def _run_task(shard: str, spec: ObjectSpec, hand: str, side: str, options: Dict[str, Any],
              threads: Optional[int], hand_path: List[str], key: str) -> Dict[str, Any]:
    """One (object, hand) task, on a Ray worker."""
    shard_path = Path(shard)
    running = shard_path.with_suffix(".running")
    running.write_text(str(os.getpid()))
    try:
        result = _native.dataset_task(shard, spec.path, spec.name, hand, side, options, mass=spec.mass,
                                      material=spec.material, threads=threads, hand_path=hand_path)
        done = shard_path.with_suffix(".done")
        tmp = done.with_suffix(f".done.tmp{os.getpid()}")
        tmp.write_text(json.dumps({"key": key, **result}))
        os.replace(tmp, done)
    finally:
        running.unlink(missing_ok=True)
    return result


def _bar(done: int, total: int, planned: int, skipped: int, started: float) -> str:
    width = 30
    fill = width * done // max(total, 1)
    rate = done / max(time.monotonic() - started, 1e-9) * 60.0
    return (f"[{'#' * fill}{'.' * (width - fill)}] {done}/{total} tasks, {planned} planned, "
            f"{skipped} already done, {rate:.1f}/min")


def plan_dataset(
    objects: Sequence[Union[str, os.PathLike, Dict[str, Any], ObjectSpec]],
    hands: Sequence[str],
    out_dir: Union[str, os.PathLike],
    ray_address: Optional[str] = None,
    *,
    side: str = "right",
    threads_per_task: int = 1,
    max_retries: int = 3,
    progress: bool = True,
    hand_path: Sequence[Union[str, os.PathLike]] = (),
    **options: Any,
) -> Dict[str, str]:
    """Plans every object with every hand on Ray and returns each hand's merged database.

    ``objects`` are files, or dicts / :class:`ObjectSpec` with ``path``, ``name``, ``mass``,
    ``material``; names must be unique. ``hands`` are what ``plan --hand`` takes (with
    ``side``). ``ray_address`` is a running cluster's (``None``: a local one, started here).
    Every further keyword is a planner option of :func:`semgrasp.plan` (``candidates``,
    ``seed``, ``max_grasps``, ``stable_planes``...). ``threads_per_task`` planner threads run
    per task, which asks Ray for as many CPUs.
    """
    import ray

    specs = [_spec(o) for o in objects]
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise _native.SemgraspError(f"object names must be unique in a dataset; repeated: {', '.join(dup)}")
    if not hands:
        raise _native.SemgraspError("name at least one hand")
    opts = planner_options(**options)
    out = Path(out_dir)
    paths = [os.fspath(p) for p in hand_path]
    if not ray.is_initialized():
        ray.init(address=ray_address, include_dashboard=False, log_to_driver=False, configure_logging=False)
    task = ray.remote(num_cpus=threads_per_task, max_retries=max_retries)(_run_task)
    pending: Dict[Any, Path] = {}
    total, skipped, planned = len(hands) * len(specs), 0, 0
    started = time.monotonic()
    for hand in hands:
        (out / "shards" / hand).mkdir(parents=True, exist_ok=True)
        for s in specs:
            shard = out / "shards" / hand / f"{s.name}.db"
            key = json.dumps({"object": [s.path, s.mass, s.material], "hand": [hand, side], "options": opts,
                              "version": _native.__version__}, sort_keys=True)
            done = shard.with_suffix(".done")
            if done.exists() and json.loads(done.read_text()).get("key") == key:
                skipped += 1
                continue
            pending[task.remote(str(shard), s, hand, side, opts, threads_per_task, paths, key)] = shard
    show = progress and sys.stderr.isatty()
    done_count = skipped
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            shard = pending.pop(ref)
            try:
                r = ray.get(ref)
            except ray.exceptions.RayTaskError as e:
                raise _native.SemgraspError(f"{shard}: {e.cause if hasattr(e, 'cause') else e}") from None
            planned += r.get("outcome") == "planned"
            done_count += 1
        if progress:
            line = _bar(done_count, total, planned, skipped, started)
            print(("\r" + line) if show else line, end="" if show else "\n", file=sys.stderr, flush=True)
    if progress and show:
        print(file=sys.stderr)
    merged = {}
    for hand in hands:
        db = out / f"{hand}.db"
        shards = [str(out / "shards" / hand / f"{s.name}.db") for s in specs]
        # Merged afresh beside the old one, which is replaced only by a complete file.
        new = out / f".{hand}.db.new"
        new.unlink(missing_ok=True)
        _native.merge(shards, str(new))
        os.replace(new, db)
        merged[hand] = str(db)
    if progress:
        rate = total / max(time.monotonic() - started, 1e-9) * 60.0
        print(f"{total} tasks ({planned} planned, {skipped} already done), {len(specs)} objects × "
              f"{len(hands)} hands: {rate:.1f} tasks/min", file=sys.stderr)
    return merged

"""Bench: `semgrasp.batch.plan_dataset` throughput on one and on two Ray workers (issue goal:
two workers ≥ 1.8× one), objects per minute over the shared YCB objects, each run from empty
shards on a fresh local Ray instance with that many CPUs, one planner thread per task.

    python python/bench/ray_throughput.py [--candidates 2000] [--hand sah_right]

Use a release build (`pip install ./python`)."""

import argparse
import os
import pathlib
import tempfile
import time

import ray

from semgrasp.batch import plan_dataset

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    data = pathlib.Path(os.environ.get("SEMGRASP_DATA", ROOT.parent / "shared" / "data"))
    os.environ.setdefault("SEMGRASP_HANDS", str(data / "hands"))
    ap = argparse.ArgumentParser()
    ap.add_argument("--candidates", type=int, default=2000)
    ap.add_argument("--hand", default="sah_right")
    a = ap.parse_args()
    objects = sorted(str(p) for p in (data / "objects").glob("ycb_*/textured.obj"))
    rates = {}
    for workers in (1, 2):
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        with tempfile.TemporaryDirectory() as out:
            t = time.perf_counter()
            plan_dataset(objects, [a.hand], out, progress=False, candidates=a.candidates, seed=3)
            seconds = time.perf_counter() - t
        ray.shutdown()
        rates[workers] = len(objects) / seconds * 60.0
        print(f"{workers} worker(s): {len(objects)} objects in {seconds:.1f} s = {rates[workers]:.1f} objects/min")
    print(f"two workers / one = {rates[2] / rates[1]:.2f} (goal >= 1.8)")


if __name__ == "__main__":
    main()

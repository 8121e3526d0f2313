"""Bench: `semgrasp.plan` from Python against `semgrasp plan --json` on the same object, seed
and threads (issue goal: Python within 5 % of the CLI). Both are timed in the same run,
alternating, as wall time of the whole call (the CLI's includes process start, loading the
object and printing its JSON; Python's includes loading the object and building the result).

    python python/bench/plan_vs_cli.py [--bin target/release/semgrasp] [--object PATH] [--runs 7]

Use a release build of both (`pip install ./python`, `cargo build --release`)."""

import argparse
import os
import pathlib
import statistics
import subprocess
import time

import semgrasp

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    data = pathlib.Path(os.environ.get("SEMGRASP_DATA", ROOT.parent / "shared" / "data"))
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "semgrasp"))
    ap.add_argument("--object", default=str(data / "objects" / "ycb_006_mustard_bottle" / "textured.obj"))
    ap.add_argument("--candidates", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    os.environ.setdefault("SEMGRASP_HANDS", str(data / "hands"))
    args = ["--candidates", str(a.candidates), "--seed", "3", "--mass", "0.603", "--threads", str(a.threads)]
    cli, py = [], []
    for _ in range(a.runs):
        t = time.perf_counter()
        subprocess.run([a.bin, "plan", a.object, *args, "--json"], check=True, capture_output=True)
        cli.append(time.perf_counter() - t)
        t = time.perf_counter()
        obj = semgrasp.Object.load(a.object, mass=0.603)
        p = semgrasp.plan(obj, "sah", candidates=a.candidates, seed=3, mass=0.603, threads=a.threads)
        py.append(time.perf_counter() - t)
    c, q = statistics.median(cli), statistics.median(py)
    print(f"plan {pathlib.Path(a.object).parent.name}, {a.candidates} candidates, {a.threads} threads, "
          f"{len(p.grasps)} kept; median of {a.runs}:")
    print(f"  CLI    {c * 1e3:8.1f} ms  (min {min(cli) * 1e3:.1f})")
    print(f"  Python {q * 1e3:8.1f} ms  (min {min(py) * 1e3:.1f})")
    print(f"  Python / CLI = {q / c:.3f} (goal <= 1.05)")


if __name__ == "__main__":
    main()

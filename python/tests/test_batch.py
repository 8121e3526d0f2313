"""Dataset planning on a local Ray cluster (a head and one worker node on the loopback
address): the merged databases equal a sequential `plan --db --all`, a killed worker and a
killed driver lose nothing; `semgrasp db merge` is atomic, checked and refuses conflicts."""

import json
import os
import re
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
import ray

import semgrasp
from semgrasp import _native
from semgrasp.batch import default_name, plan_dataset
from conftest import DATA, cli, cli_error

OBJECTS = sorted(str(p) for p in (DATA / "objects").glob("ycb_*/textured.obj"))
HANDS = ["sah_right", "sah_left"]
OPTIONS = {"candidates": 40, "seed": 3, "max_grasps": 10}
TIMING = ("created", "updated")


def _ray(*args):
    ray_cli = os.path.join(os.path.dirname(sys.executable), "ray")
    subprocess.run([ray_cli, *args], check=True, capture_output=True, timeout=120)


@pytest.fixture(scope="module")
def cluster():
    """A head and one worker node, one CPU each, the head's GCS on the loopback address."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    common = ["--node-ip-address=127.0.0.1", "--num-cpus=1", "--disable-usage-stats",
              "--dashboard-agent-listen-port=0", "--object-store-memory=100000000"]
    address = f"127.0.0.1:{port}"
    # Ray 2.61 authenticates every cluster by a shared token: the nodes started here and this
    # driver share one made for the run.
    import secrets

    before = os.environ.get("RAY_AUTH_TOKEN")
    os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    _ray("start", "--head", f"--port={port}", "--include-dashboard=false", *common)
    try:
        _ray("start", f"--address={address}", *common)
        ray.init(address=address, log_to_driver=False)
        assert len([n for n in ray.nodes() if n["Alive"]]) == 2
        yield address
    finally:
        ray.shutdown()
        _ray("stop", "--force")
        if before is None:
            os.environ.pop("RAY_AUTH_TOKEN", None)
        else:
            os.environ["RAY_AUTH_TOKEN"] = before


def exported(db, name):
    """An object as `db export` gives it, without the times of day."""
    d = json.loads(cli("db", "export", name, "--db", str(db)).stdout)
    for k in TIMING:
        d.pop(k)
    run = d["run"]
    for k in ("started", "seconds"):
        run.pop(k)
    run["stats"].pop("per_candidate_ms")
    return d


@pytest.fixture(scope="module")
def sequential(tmp_path_factory):
    """The reference: each hand's database made by `db add` and `plan --db --all`, in order."""
    d = tmp_path_factory.mktemp("sequential")
    dbs = {}
    for hand in HANDS:
        db = d / f"{hand}.db"
        for o in OBJECTS:
            cli("db", "add", o, "--db", str(db))
        cli("plan", "--db", str(db), "--all", "--hand", hand, "--candidates", "40", "--seed", "3",
            "--max-grasps", "10")
        dbs[hand] = db
    return dbs


def test_a_dataset_run_with_a_killed_worker_equals_sequential_planning(cluster, sequential, tmp_path):
    out = tmp_path / "out"
    # Kill the first worker process that starts a task: Ray retries its task elsewhere.
    killer = subprocess.Popen([sys.executable, "-c", f"""
import pathlib, time, os, signal
root = pathlib.Path({str(out)!r})
deadline = time.monotonic() + 300
while time.monotonic() < deadline:
    for r in root.glob('shards/*/*.running'):
        try:
            pid = int(r.read_text())
        except (ValueError, OSError):
            continue
        os.kill(pid, signal.SIGKILL)
        print(r.stem, flush=True)
        raise SystemExit(0)
    time.sleep(0.01)
"""], stdout=subprocess.PIPE, text=True)
    merged = plan_dataset(OBJECTS, HANDS, out, ray_address=cluster, progress=False, **OPTIONS)
    killed = killer.communicate(timeout=60)[0].strip()
    assert killed, "no task was seen running"
    for hand in HANDS:
        names = [default_name(o) for o in OBJECTS]
        assert semgrasp.Store.open(merged[hand]).objects() == names
        for n in names:
            assert exported(merged[hand], n) == exported(sequential[hand], n), (hand, n)
    assert not list(out.glob("shards/*/*.running"))


def test_a_killed_driver_resumes_and_skips_finished_shards(cluster, sequential, tmp_path):
    out = tmp_path / "out"
    script = f"""
import sys
sys.path.insert(0, {os.path.dirname(__file__)!r})
from semgrasp.batch import plan_dataset
plan_dataset({OBJECTS!r}, ["sah_right"], {str(out)!r}, ray_address={cluster!r}, progress=True,
             **{OPTIONS!r})
"""
    driver = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    # Kill it once two tasks are done.
    while len(list(out.glob("shards/*/*.done"))) < 2:
        assert driver.poll() is None, driver.stderr.read()
        time.sleep(0.02)
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    first = {p: p.stat().st_mtime_ns for p in out.glob("shards/*/*.done")}
    merged = plan_dataset(OBJECTS, ["sah_right"], out, ray_address=cluster, progress=False, **OPTIONS)
    # The shards finished before the kill were not redone.
    for p, t in first.items():
        assert p.stat().st_mtime_ns == t, p
    for n in [default_name(o) for o in OBJECTS]:
        assert exported(merged["sah_right"], n) == exported(sequential["sah_right"], n), n


def test_db_merge_is_checked_atomic_and_finds_duplicates(sequential, tmp_path):
    a = tmp_path / "a.db"
    cli("db", "add", OBJECTS[0], "--db", str(a))
    b = tmp_path / "b.db"
    cli("db", "add", OBJECTS[1], "--db", str(b))
    out = tmp_path / "out.db"
    cli("db", "merge", str(a), str(b), "--db", str(out))
    assert semgrasp.Store.open(out).objects() == [default_name(OBJECTS[0]), default_name(OBJECTS[1])]
    # Merging again changes nothing: the same objects with the same runs are already there.
    assert "0 objects added, 2 already there" in cli("db", "merge", str(a), str(b), "--db", str(out)).stdout
    # The same scan under another name is a duplicate, found by content.
    c = tmp_path / "c.db"
    cli("db", "add", OBJECTS[0], "--db", str(c), "--name", "again")
    msg = cli_error("db", "merge", str(c), "--db", str(out))
    assert "same content as object" in msg and str(c) in msg
    # Another object of a name already merged is a conflict; nothing is changed.
    d = tmp_path / "d.db"
    cli("db", "add", OBJECTS[2], "--db", str(d), "--name", default_name(OBJECTS[0]))
    assert "hold different objects or runs of that name" in cli_error("db", "merge", str(d), "--db", str(out))
    # A damaged shard is refused before anything is written.
    bad = tmp_path / "bad.db"
    bad.write_bytes(a.read_bytes()[:4096] + b"\0" * 8192)
    assert str(bad) in cli_error("db", "merge", str(a), str(bad), "--db", str(tmp_path / "new.db"))
    assert not (tmp_path / "new.db").exists()
    assert not list(tmp_path.glob(".*merging*"))
    assert sqlite3.connect(out).execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    # The merged grasps are the sequential ones, bit for bit (through the native merge too).
    r = _native.merge([str(sequential["sah_left"])], str(tmp_path / "copy.db"))
    assert r["added"] == [default_name(o) for o in OBJECTS]
    for n in r["added"]:
        assert exported(tmp_path / "copy.db", n) == exported(sequential["sah_left"], n)


def test_bad_datasets_raise_before_or_with_the_task_s_message(cluster, tmp_path):
    with pytest.raises(semgrasp.SemgraspError, match="repeated: a"):
        plan_dataset(["a/textured.obj", "a/textured.obj"], HANDS, tmp_path, ray_address=cluster)
    with pytest.raises(semgrasp.SemgraspError, match="unknown planner options: candidate"):
        plan_dataset(OBJECTS[:1], HANDS, tmp_path, ray_address=cluster, candidate=5)
    missing = tmp_path / "missing.obj"
    with pytest.raises(semgrasp.SemgraspError, match=re.escape(f"{missing}: cannot read the file")):
        plan_dataset([missing], ["sah_right"], tmp_path / "out", ray_address=cluster, progress=False)
    assert not list((tmp_path / "out").glob("shards/*/*.running"))

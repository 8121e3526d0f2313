"""`semgrasp.Store` against `semgrasp query --json` on a database `plan --db` made, and bad
databases."""

import json

import numpy as np
import pytest

import semgrasp
from conftest import DATA, cli, cli_error, cli_json, same


MUG = str(DATA / "objects" / "ycb_025_mug" / "textured.obj")


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    d = tmp_path_factory.mktemp("store") / "objects.db"
    cli("db", "add", "--db", str(d), "--name", "mug", MUG)
    cli("plan", "--db", str(d), "--object", "mug", "--candidates", "150", "--seed", "3", "--stable-planes")
    return d


SCENE = {"obstacles": [{"name": "wall", "shape": {"type": "box", "half_extents": [0.01, 0.3, 0.3]},
                        "pose": {"translation": [0.09, 0.0, 0.8], "rotation": [1.0, 0.0, 0.0, 0.0]}}]}


def test_query_matches_the_cli(db, tmp_path):
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(SCENE))
    s = semgrasp.Store.open(db)
    assert s.objects() == ["mug"]
    for pose in ["stable:0@0,0,0.7", "stable:1:0.5@0.1,0,0.7"]:
        j = cli_json("query", "--db", str(db), "--object", "mug", "--pose", pose, "--scene", str(scene),
                     "--limit", "5", "--explain", "--json")
        r = s.query("mug", pose, obstacles=SCENE["obstacles"], limit=5, explain=True)
        assert r.stored == j["stored"] > 0
        assert [a.rank for a in r.grasps] == [a["rank"] for a in j["grasps"]]
        for a, b in zip(r.grasps, j["grasps"]):
            for k in ["palm_pose", "start_palm_pose", "approach", "dofs", "theta_ref", "torques", "forces"]:
                assert same(getattr(a, k), b[k]), k
        assert r.rejected == j["rejected"]


def test_a_4x4_pose_is_the_same_question_as_its_json(db, tmp_path):
    scene = tmp_path / "empty.json"
    scene.write_text('{"obstacles": []}')
    pose = np.eye(4)
    pose[:3, 3] = [0.2, 0.1, 0.9]
    j = cli_json("query", "--db", str(db), "--object", "mug", "--pose", json.dumps(pose.tolist()),
                 "--scene", str(scene), "--json")
    r = semgrasp.Store.open(db).query("mug", pose)
    assert [a.rank for a in r.grasps] == [a["rank"] for a in j["grasps"]]
    assert len(r.grasps) > 0


def test_bad_databases_and_questions_raise(db, tmp_path):
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"not a database at all" * 100)
    with pytest.raises(semgrasp.SemgraspError) as e:
        semgrasp.Store.open(junk)
    assert "database" in str(e.value) and str(junk) in str(e.value)
    s = semgrasp.Store.open(db)
    scene = tmp_path / "empty.json"
    scene.write_text('{"obstacles": []}')
    for pose, want in [("stable:99@0,0,0", "no stable plane 99"), ("sideways", "a pose is stable:K")]:
        message = cli_error("query", "--db", str(db), "--object", "mug", "--pose", pose, "--scene", str(scene))
        with pytest.raises(semgrasp.SemgraspError) as e:
            s.query("mug", pose)
        assert want in str(e.value) and str(e.value) == message
    with pytest.raises(semgrasp.SemgraspError, match="no object named"):
        s.query("cup", "stable:0@0,0,0")
    with pytest.raises(semgrasp.SemgraspError, match="unknown --task"):
        s.query("mug", "stable:0@0,0,0", task="juggle")
    with pytest.raises(semgrasp.SemgraspError, match="obstacles"):
        s.query("mug", "stable:0@0,0,0", obstacles=[{"name": "x", "shape": {"type": "blob"}, "pose": {}}])

"""`semgrasp.simulate` and `semgrasp.analyze` against the CLI's JSON, and analyze against a
closed form."""

import json

import numpy as np
import pytest

import semgrasp
from conftest import cli_error, cli_json, same


def test_simulate_default_start_matches_the_cli():
    j = cli_json("simulate", "--json")
    s = semgrasp.simulate(semgrasp.Object.load(), semgrasp.Hand.load("sah_right"))
    assert s.failure == j["failure"]
    assert same(s.palm_pose, j["palm_pose"]) and same(s.dofs, j["dofs"])
    assert same(s.contact_points, [c["point"] for c in j["contacts"]])
    assert same(s.contact_normals, [c["normal"] for c in j["contacts"]])
    assert s.contact_links == [c["link"] for c in j["contacts"]]
    assert s.contact_fingers == [c["finger"] for c in j["contacts"]]
    assert s.toc_queries == j["toc_queries"] and s.iterations == j["iterations"]


def test_simulate_a_given_start_matches_the_cli(mustard):
    palm = {"translation": [-0.15, 0.0, 0.09], "rotation": [1.0, 0.0, 0.0, 0.0]}
    j = cli_json("simulate", str(mustard), "--palm", json.dumps(palm), "--approach", "1,0,0",
                 "--preshape", "precision", "--json")
    pose = np.eye(4)
    pose[:3, 3] = palm["translation"]
    s = semgrasp.simulate(semgrasp.Object.load(mustard), semgrasp.Hand.load("sah_right"),
                          palm_pose=pose, approach=[1, 0, 0], preshape="precision")
    assert s.failure == j["failure"]
    assert same(s.palm_pose, j["palm_pose"]) and same(s.dofs, j["dofs"])
    assert s.contact_links == [c["link"] for c in j["contacts"]]
    # Every contact lies within the threshold of its link (the closing rule's 0.1 mm).
    assert np.all(s.contact_distances <= 1e-4 + 1e-12)


def test_simulate_bad_input_raises():
    mug, hand = semgrasp.Object.load(), semgrasp.Hand.load("sah_right")
    with pytest.raises(semgrasp.SemgraspError, match="no preshape"):
        semgrasp.simulate(mug, hand, preshape="fist")
    with pytest.raises(semgrasp.SemgraspError, match="positive length"):
        semgrasp.simulate(mug, hand, threshold=-1.0)
    with pytest.raises(semgrasp.SemgraspError, match="approach must be 3 numbers"):
        semgrasp.simulate(mug, hand, approach=[1, 0])


SQUEEZE = {
    # Two opposing frictional contacts on a sphere of radius 5 cm around its centre, and a third
    # and fourth across: a planar-symmetric grasp the CLI tests know.
    "center_of_mass": [0.0, 0.0, 0.0],
    "torque_radius": 0.05,
    "friction": 0.5,
    "mass": 0.2,
    "contacts": [
        {"point": [0.05, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0]},
        {"point": [-0.05, 0.0, 0.0], "normal": [1.0, 0.0, 0.0]},
        {"point": [0.0, 0.05, 0.0], "normal": [0.0, -1.0, 0.0]},
        {"point": [0.0, -0.05, 0.0], "normal": [0.0, 1.0, 0.0]},
    ],
}


def test_analyze_matches_the_cli_and_the_weight_balances(tmp_path):
    f = tmp_path / "grasp.json"
    f.write_text(json.dumps(SQUEEZE))
    j = cli_json("analyze", str(f), "--json")
    pts = [c["point"] for c in SQUEEZE["contacts"]]
    nrm = [c["normal"] for c in SQUEEZE["contacts"]]
    a = semgrasp.analyze(pts, nrm, center_of_mass=[0, 0, 0], friction=0.5, mass=0.2, torque_radius=0.05)
    for k in ["epsilon", "epsilon_upper", "volume", "force_closure", "closure_margin", "status", "objective"]:
        assert getattr(a, k) == j[k], k
    assert same(a.forces, j["forces"])
    assert a.force_closure
    # The forces hold the weight: they sum to −m·g.
    np.testing.assert_allclose(a.forces.sum(axis=0), [0, 0, 0.2 * 9.81], atol=1e-6)


def test_analyze_bad_input_raises_the_cli_s_message(tmp_path):
    bad = dict(SQUEEZE, friction=-1.0)
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(bad))
    message = cli_error("analyze", str(f))
    pts = [c["point"] for c in bad["contacts"]]
    nrm = [c["normal"] for c in bad["contacts"]]
    with pytest.raises(semgrasp.SemgraspError) as e:
        semgrasp.analyze(pts, nrm, center_of_mass=[0, 0, 0], friction=-1.0, mass=0.2, torque_radius=0.05)
    # The CLI names the file first; the rest is the same.
    assert message == f"{f}: {e.value}"
    with pytest.raises(semgrasp.SemgraspError, match=r"\(n, 3\)"):
        semgrasp.analyze([[0, 0]], [[1, 0]], center_of_mass=[0, 0, 0], friction=0.5, mass=1, torque_radius=1)

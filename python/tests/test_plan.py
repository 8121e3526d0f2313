"""`semgrasp.plan` against `semgrasp plan --json` for the same seed: the same grasps, bit for
bit, whatever the thread counts."""

import numpy as np
import pytest

import semgrasp
from conftest import cli_json, same

GRASP_ARRAYS = ["palm_pose", "start_palm_pose", "start_dofs", "approach", "dofs", "gravity", "forces", "torques", "theta_ref"]
GRASP_FLOATS = ["epsilon", "epsilon_upper", "volume", "resisted_force", "resisted_torque", "planned_disturbance"]


def assert_same_plan(p: semgrasp.Plan, j: dict) -> None:
    assert p.hands == j["hands"]
    assert (p.candidates, p.force_closure) == (j["candidates"], j["force_closure"])
    assert same(p.friction, j["friction"]) and p.mass == j["mass"] and same(p.gravity, j["gravity"])
    assert p.torque_radius == j["torque_radius"]
    assert p.stats["rejections"] == j["stats"]["rejections"]
    assert len(p.grasps) == len(j["grasps"]) > 0
    for g, h in zip(p.grasps, j["grasps"]):
        assert (g.hand, g.side, g.preshape) == (h["hand"], h["side"], h["preshape"])
        assert g.half == h.get("half")
        for k in GRASP_ARRAYS:
            assert same(getattr(g, k), h[k]), k
        for k in GRASP_FLOATS:
            assert getattr(g, k) == h[k], k
        assert same(g.contact_points, [c["point"] for c in h["contacts"]])
        assert same(g.contact_normals, [c["normal"] for c in h["contacts"]])
        assert g.contact_links == [c["link"] for c in h["contacts"]]
        assert g.stable_planes == h["stable_planes"]
        assert [list(r) for r in g.regrasp_pairs] == h["regrasp_pairs"]
        assert g.bimanual_pairs == h["bimanual_pairs"]
    assert len(p.stable_planes) == len(j["stable_planes"])
    for s, t in zip(p.stable_planes, j["stable_planes"]):
        assert same(s["normal"], t["normal"]) and same(s["point"], t["point"])
        assert s["probability"] == t["probability"] and s["manual"] == t["manual"]


def test_default_mug_matches_the_cli_bit_for_bit():
    j = cli_json("plan", "--candidates", "150", "--seed", "7", "--threads", "1", "--json")
    p = semgrasp.plan(semgrasp.Object.load(), "sah", candidates=150, seed=7, threads=2)
    assert_same_plan(p, j)


def test_a_ycb_scan_at_its_real_mass_matches_the_cli(mustard):
    args = ["--candidates", "120", "--seed", "3", "--mass", "0.603", "--max-grasps", "20"]
    j = cli_json("plan", str(mustard), *args, "--json")
    p = semgrasp.plan(semgrasp.Object.load(mustard), "sah", candidates=120, seed=3, mass=0.603, max_grasps=20)
    assert p.mass == 0.603
    assert_same_plan(p, j)


def test_stable_planes_give_the_cli_s_per_plane_counts_and_grasps():
    j = cli_json("plan", "--candidates", "150", "--seed", "3", "--stable-planes", "--json")
    p = semgrasp.plan(semgrasp.Object.load(), candidates=150, seed=3, stable_planes=True)
    assert_same_plan(p, j)
    assert p.stats["per_plane"], "stable_planes=True reports each resting pose"
    for a, b in zip(p.stats["per_plane"], j["stats"]["per_plane"]):
        assert a == b
    assert any(g.stable_planes for g in p.grasps)


def test_a_hand_object_and_the_left_side_give_the_cli_s_left_plan():
    j = cli_json("plan", "--hand", "sah_left", "--candidates", "80", "--seed", "2", "--json")
    hand = semgrasp.Hand.load("sah_left")
    p = semgrasp.plan(semgrasp.Object.load(), hand, candidates=80, seed=2)
    assert_same_plan(p, j)
    q = semgrasp.plan(semgrasp.Object.load(), "sah", side="left", candidates=80, seed=2)
    assert_same_plan(q, j)


def test_the_grasps_theta_ref_is_theta_plus_k_inverse_tau():
    hand = semgrasp.Hand.load("sah_right")
    p = semgrasp.plan(semgrasp.Object.load(), hand, candidates=100, seed=5)
    k = np.array([d.stiffness for d in hand.dofs])
    for g in p.grasps:
        np.testing.assert_allclose(g.theta_ref, g.dofs + g.torques / k, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"hand": "no_such_hand"}, "loading hand no_such_hand: no_such_hand: no built-in hand of that name"),
        ({"side": "up"}, "side must be right, left or both"),
        ({"rank": "speed"}, "rank must be epsilon or disturbance"),
        ({"threads": 0}, "threads must be at least 1"),
        ({"friction": float("nan")}, "friction"),
    ],
)
def test_bad_options_raise_semgrasp_errors(kwargs, message):
    with pytest.raises(semgrasp.SemgraspError, match=message):
        semgrasp.plan(semgrasp.Object.load(), candidates=10, **kwargs)


def test_bimanual_grasps_name_their_half_as_the_cli_does():
    j = cli_json("plan", "--bimanual", "--candidates", "800", "--seed", "3", "--json")
    p = semgrasp.plan(semgrasp.Object.load(), bimanual=True, candidates=800, seed=3)
    assert_same_plan(p, j)
    assert {(g.side, g.half) for g in p.grasps} == {("left", "positive"), ("right", "negative")}
    for g in p.grasps:
        assert all(p.grasps[k].half != g.half for k in g.bimanual_pairs)


def test_min_planned_is_the_cli_s_and_the_default_keeps_every_grip():
    j = cli_json("plan", "--candidates", "150", "--seed", "7", "--min-planned", "0.1", "--json")
    some = semgrasp.plan(semgrasp.Object.load(), "sah", candidates=150, seed=7, min_planned=0.1)
    assert_same_plan(some, j)
    assert some.stats["rejections"].get("disturbance_below_minimum", 0) > 0
    assert some.grasps and all(g.planned_disturbance >= 0.1 for g in some.grasps)
    every = semgrasp.plan(semgrasp.Object.load(), "sah", candidates=150, seed=7)
    assert "disturbance_below_minimum" not in every.stats["rejections"]
    assert any(g.planned_disturbance < 0.1 for g in every.grasps)

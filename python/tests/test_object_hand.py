"""Objects and hands from Python: properties against closed forms and `semgrasp inspect
--json`, forward kinematics against `semgrasp hand show --json` and the palm-pose rule."""

import numpy as np
import pytest

import semgrasp
from conftest import cli_error, cli_json, same


def box_obj(path, a, b, c):
    """An axis-aligned a × b × c box (metres) centred at the origin, outward-wound."""
    v = [(x, y, z) for x in (-a / 2, a / 2) for y in (-b / 2, b / 2) for z in (-c / 2, c / 2)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    with open(path, "w") as f:
        for p in v:
            f.write("v %r %r %r\n" % p)
        for q in quads:
            f.write("f %d %d %d %d\n" % tuple(i + 1 for i in q))
    return path


def test_a_box_s_mass_properties_are_the_closed_forms(tmp_path):
    a, b, c, m = 0.1, 0.2, 0.3, 1.5
    o = semgrasp.Object.load(box_obj(tmp_path / "box.obj", a, b, c), mass=m, units="m")
    assert o.mass == m
    assert o.volume == pytest.approx(a * b * c, rel=1e-12)
    np.testing.assert_allclose(o.center_of_mass, 0, atol=1e-12)
    closed = m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(o.inertia, closed, rtol=1e-9, atol=1e-15)
    assert len(o.hull_vertices) == 8
    # Six faces to rest on, the probabilities a distribution, the normals the ± axes.
    assert len(o.stable_planes) == 6
    assert sum(s.probability for s in o.stable_planes) == pytest.approx(1.0, abs=1e-9)
    normals = sorted(tuple(np.round(s.normal, 12)) for s in o.stable_planes)
    assert normals == sorted(tuple(float(x) for x in v) for v in np.vstack([np.eye(3), -np.eye(3)]))
    assert o.torque_radius == pytest.approx(np.linalg.norm([a, b, c]) / 2, rel=1e-12)


def test_properties_match_inspect_json(mustard):
    o = semgrasp.Object.load(mustard, mass=0.603)
    j = cli_json("inspect", str(mustard), "--mass", "0.603", "--json")
    assert o.mass == j["mass"] and o.torque_radius == j["torque_radius"]
    assert same(o.center_of_mass, j["center_of_mass"]) and same(o.inertia, j["inertia"])
    assert o.units == j["units"]
    assert len(o.stable_planes) == len(j["stable_planes"])
    for s, t in zip(o.stable_planes, j["stable_planes"]):
        assert same(s.normal, t["normal"]) and s.probability == t["probability"]
    assert o.vertices.shape[1] == 3 and o.triangles.dtype == np.uint32
    assert o.triangles.max() < len(o.vertices)


def test_a_material_spreads_the_mass_as_inspect_does(tmp_path, mustard):
    # A cardboard box shell: 700 kg/m³ × 0.5 mm × area, and a thin box's plate inertia.
    a, b, c = 0.1, 0.2, 0.3
    o = semgrasp.Object.load(box_obj(tmp_path / "box.obj", a, b, c), units="m", material="cardboard")
    area = 2 * (a * b + b * c + c * a)
    assert o.mass == pytest.approx(700 * 0.5e-3 * area, rel=1e-12)
    assert o.material == "cardboard" and o.mass_body.startswith("shell")
    j = cli_json("inspect", str(mustard), "--material", "plastic-shell", "--json")
    m = semgrasp.Object.load(mustard, material="plastic-shell")
    assert m.mass == j["mass"] and same(m.center_of_mass, j["center_of_mass"]) and same(m.inertia, j["inertia"])
    assert m.mass_body == j["mass_body"]
    with pytest.raises(semgrasp.SemgraspError, match='unknown material "jelly"'):
        semgrasp.Object.load(mustard, material="jelly")


def test_missing_and_broken_files_raise_the_cli_s_message(tmp_path):
    for path in [tmp_path / "absent.obj", tmp_path / "broken.obj"]:
        if path.name == "broken.obj":
            path.write_text("v 0 0 0\nv nan 1 0\nf 1 2 3\n")
        with pytest.raises(semgrasp.SemgraspError) as e:
            semgrasp.Object.load(path)
        assert str(e.value) == cli_error("inspect", str(path))
    with pytest.raises(semgrasp.SemgraspError, match="units must be m, cm or mm"):
        semgrasp.Object.load(units="inch")


def test_fk_matches_hand_show_bit_for_bit():
    h = semgrasp.Hand.load("sah_right")
    j = cli_json("hand", "show", "sah_right", "--preshape", "power", "--json")
    poses = h.fk(h.preshapes["power"])
    assert [l["name"] for l in j["links"]] == h.links
    for p, l in zip(poses, j["links"]):
        assert same(p, l["pose"]), l["name"]
    assert h.dof_names == [d["name"] for d in j["dofs"]]
    assert same(h.preshapes["power"], j["dof_values"])


def test_fk_in_the_object_frame_puts_the_palm_at_the_palm_pose():
    # The Shadow hand's palm frame is offset and turned from its root link (the SAH's is not).
    h = semgrasp.Hand.load("shadow_right")
    assert not np.allclose(h.palm_pose, np.eye(4))
    rng = np.random.default_rng(4)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    palm = np.eye(4)
    palm[:3, :3], palm[:3, 3] = q, [0.1, -0.2, 0.3]
    dofs = next(iter(h.preshapes.values()))
    world = h.fk(dofs, palm)
    local = h.fk(dofs)
    root = h.links.index(h.root)
    # The root sits at palm_pose · palm⁻¹, every link follows it rigidly.
    np.testing.assert_allclose(world[root] @ h.palm_pose, palm, atol=1e-12)
    for w, l in zip(world, local):
        np.testing.assert_allclose(w, world[root] @ l, atol=1e-12)


def test_bad_hands_and_dofs_raise():
    with pytest.raises(semgrasp.SemgraspError) as e:
        semgrasp.Hand.load("no_such_hand")
    assert str(e.value) == cli_error("hand", "show", "no_such_hand")
    h = semgrasp.Hand.load("sah_right")
    with pytest.raises(semgrasp.SemgraspError, match="13 numbers"):
        h.fk([0.0, 1.0])
    with pytest.raises(semgrasp.SemgraspError, match="finite"):
        h.fk([float("nan")] * 13)
    with pytest.raises(semgrasp.SemgraspError, match="palm_pose: pose: the pose matrix is not rigid"):
        h.fk(h.preshapes["power"], np.diag([2.0, 1, 1, 1]))


def test_a_bare_urdf_loads_with_derived_values():
    from conftest import DATA

    urdf = next((DATA / "hands").rglob("allegro_hand_right.urdf"))
    h = semgrasp.Hand.load(urdf)
    assert h.derived, "a URDF without a sidecar says which values were derived"
    assert all(d.stiffness > 0 for d in h.dofs)
    assert h.preshapes


def test_fk_gives_the_link_poses_of_a_simulated_grasp():
    h = semgrasp.Hand.load("sah_right")
    s = semgrasp.simulate(semgrasp.Object.load(), h)
    np.testing.assert_allclose(h.fk(s.dofs, s.palm_pose), s.link_poses, atol=1e-12)

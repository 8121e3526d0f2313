"""`semgrasp export`: the MJCF scene loads in MuJoCo with semgrasp's link poses and contacts on
the hand's geoms; DexGraspNet, BODex and GraspIt! files carry the same poses and joints."""

import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import semgrasp
from conftest import DATA, cli, cli_error

import mujoco  # noqa: E402  (the test command installs it: the MJCF must load in MuJoCo itself)


@pytest.fixture(scope="module")
def mug_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    plan = d / "plan.json"
    plan.write_text(cli("plan", "--candidates", "120", "--seed", "3", "--max-grasps", "6", "--json").stdout)
    return plan, json.loads(plan.read_text())


def euler_sxyz(rx, ry, rz):
    """transforms3d's euler2mat(rx, ry, rz, 'sxyz') = Rz Ry Rx."""
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rot_z @ rot_y @ rot_x


def quat_matrix(w, x, y, z):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def box_distance(p, size):
    """Unsigned distance from a point (geom frame) to a box's surface."""
    q = np.abs(p) - size
    outside = np.linalg.norm(np.maximum(q, 0))
    inside = min(max(q[0], q[1], q[2]), 0.0)
    return abs(outside + inside)


@pytest.mark.parametrize("k", [0, 3])
def test_the_mjcf_scene_loads_with_semgrasp_s_link_poses_and_contacts(mug_plan, tmp_path, k):
    plan_file, plan = mug_plan
    out = tmp_path / "scene.xml"
    cli("export", str(plan_file), "--format", "mjcf", "--grasp", str(k), "--out", str(out))
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
    mujoco.mj_kinematics(m, d)
    g = plan["grasps"][k]
    hand = semgrasp.Hand.load(g["hand"])
    poses = hand.fk(g["dofs"], np.array(g["palm_pose"]))
    for name, pose in zip(hand.links, poses):
        b = m.body(name).id
        np.testing.assert_allclose(d.xpos[b], pose[:3, 3], atol=1e-6, err_msg=name)
        np.testing.assert_allclose(d.xmat[b].reshape(3, 3), pose[:3, :3], atol=1e-6, err_msg=name)
    # Every planned contact lies on a geom of its link (the SAH's links are boxes).
    for c in g["contacts"]:
        b = m.body(c["link"]).id
        gaps = []
        for gi in range(m.ngeom):
            if m.geom_bodyid[gi] != b or m.geom_type[gi] != mujoco.mjtGeom.mjGEOM_BOX:
                continue
            local = d.geom_xmat[gi].reshape(3, 3).T @ (np.array(c["point"]) - d.geom_xpos[gi])
            gaps.append(box_distance(local, m.geom_size[gi]))
        assert gaps and min(gaps) <= 2e-4, (c["link"], gaps)
    # The actuators hold θ_ref with the hand's K; the object is free with the plan's mass.
    np.testing.assert_allclose(m.key("grasp").ctrl, g["theta_ref"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], [x.stiffness for x in hand.dofs])
    obj = m.body("object").id
    assert m.body_mass[obj] == pytest.approx(plan["mass"], rel=1e-9)
    assert m.jnt_type[m.body_jntadr[obj]] == mujoco.mjtJoint.mjJNT_FREE
    np.testing.assert_allclose(m.opt.gravity, plan["gravity"])
    # It steps: a short run under the servos stays finite.
    d.ctrl[:] = m.key("grasp").ctrl
    for _ in range(50):
        mujoco.mj_step(m, d)
    assert np.all(np.isfinite(d.qpos))


def test_dexgraspnet_and_bodex_carry_the_root_pose_and_joint_values(mug_plan, tmp_path):
    plan_file, plan = mug_plan
    npy, npz, xml = tmp_path / "mug.npy", tmp_path / "mug.npz", tmp_path / "mug.xml"
    cli("export", str(plan_file), "--format", "dexgraspnet", "--out", str(npy))
    cli("export", str(plan_file), "--format", "bodex", "--out", str(npz))
    data = np.load(npy, allow_pickle=True)
    bodex = np.load(npz)
    assert len(data) == len(plan["grasps"]) == bodex["robot_pose"].shape[0]
    hand = semgrasp.Hand.load(plan["grasps"][0]["hand"])
    root = hand.links.index(hand.root)
    names = list(bodex["joint_names"])
    for i, g in enumerate(plan["grasps"]):
        cli("export", str(plan_file), "--format", "mjcf", "--grasp", str(i), "--out", str(xml))
        m = mujoco.MjModel.from_xml_path(str(xml))
        qpos = {m.joint(j).name: m.key("grasp").qpos[m.jnt_qposadr[m.joint(j).id]] for j in range(m.njnt - 1)}
        want = hand.fk(g["dofs"], np.array(g["palm_pose"]))[root]
        q = data[i]["qpos"]
        np.testing.assert_allclose([q["WRJTx"], q["WRJTy"], q["WRJTz"]], want[:3, 3], atol=1e-12)
        np.testing.assert_allclose(euler_sxyz(q["WRJRx"], q["WRJRy"], q["WRJRz"]), want[:3, :3], atol=1e-9)
        for j, v in qpos.items():
            assert q[j] == pytest.approx(v, abs=1e-12), j
        start = hand.fk(g["start_dofs"], np.array(g["start_palm_pose"]))[root]
        st = data[i]["qpos_st"]
        np.testing.assert_allclose([st["WRJTx"], st["WRJTy"], st["WRJTz"]], start[:3, 3], atol=1e-12)
        pregrasp, grasp, squeeze = bodex["robot_pose"][i]
        np.testing.assert_allclose(grasp[:3], want[:3, 3], atol=1e-12)
        np.testing.assert_allclose(quat_matrix(*grasp[3:7]), want[:3, :3], atol=1e-9)
        np.testing.assert_allclose(pregrasp[:3], start[:3, 3], atol=1e-12)
        np.testing.assert_allclose(grasp[7:], [qpos[n] for n in names], atol=1e-12)
        # The squeeze stage is θ_ref on every joint (the SAH's coupled joints follow their DOF).
        assert np.all(np.abs(squeeze[7:] - grasp[7:]) < 1.0) and not np.allclose(squeeze[7:], grasp[7:])
    assert str(bodex["obj_path"][0]) == plan["source"]


def full_transform(text):
    q, t = re.match(r"\(([^)]*)\)\[([^\]]*)\]", text.strip()).groups()
    return np.array(q.split(), dtype=float), np.array(t.split(), dtype=float)


def test_graspit_world_of_the_published_dlr_flask_grasp(tmp_path):
    # GraspIt!'s example world (grasps/graspit_dlr_flask): the flask and the DLR hand, poses
    # (w x y z)[mm]. Its grasp in the flask's frame, exported, is the same world with the flask
    # at the identity: the robot at flask⁻¹ · robot.
    world = ET.parse(next((DATA / "grasps" / "graspit_dlr_flask").glob("*.xml"))).getroot()
    fq, ft = full_transform(world.find("graspableBody/transform/fullTransform").text)
    rq, rt = full_transform(world.find("robot/transform/fullTransform").text)
    dofs = [float(v) for v in world.find("robot/dofValues").text.split()]

    def pose(q, t):
        p = np.eye(4)
        p[:3, :3], p[:3, 3] = quat_matrix(*(q / np.linalg.norm(q))), t / 1000.0
        return p

    hand = semgrasp.Hand.load("dlr_hand_ii")
    robot_in_flask = np.linalg.inv(pose(fq, ft)) @ pose(rq, rt)
    palm = robot_in_flask @ hand.palm_pose
    flask = DATA / "objects" / "graspit_flask" / "flask.xml"
    g = {"hand": "dlr_hand_ii", "palm_pose": palm.tolist(), "start_palm_pose": palm.tolist(), "dofs": dofs,
         "start_dofs": dofs, "theta_ref": dofs}
    plan = {"object": "flask", "source": str(flask), "units": "mm", "hands": ["dlr_hand_ii"], "friction": [0.5],
            "mass": 0.3, "gravity": [0, 0, -9.81], "grasps": [g]}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    out = tmp_path / "world.xml"
    cli("export", str(tmp_path / "plan.json"), "--format", "graspit", "--out", str(out))
    w = ET.parse(out).getroot()
    assert w.find("graspableBody/filename").text == str(flask)
    oq, ot = full_transform(w.find("graspableBody/transform/fullTransform").text)
    assert np.allclose(oq, [1, 0, 0, 0]) and np.allclose(ot, 0)
    q, t = full_transform(w.find("robot/transform/fullTransform").text)
    np.testing.assert_allclose(t, robot_in_flask[:3, 3] * 1000.0, atol=1e-9)
    np.testing.assert_allclose(quat_matrix(*q), robot_in_flask[:3, :3], atol=1e-12)
    assert [float(v) for v in w.find("robot/dofValues").text.split()] == dofs
    # The published transform composes back: flask · exported robot = published robot.
    np.testing.assert_allclose((pose(fq, ft) @ pose(q, t))[:3, 3], rt / 1000.0, atol=1e-9)


def test_bad_exports_fail_with_a_message_and_leave_nothing(mug_plan, tmp_path):
    plan_file, plan = mug_plan
    out = tmp_path / "w.xml"
    assert "is not a GraspIt! hand" in cli_error("export", str(plan_file), "--format", "graspit", "--out", str(out))
    n = len(plan["grasps"])
    assert f"--grasp 99: default mug has grasps 0 to {n - 1}" in cli_error(
        "export", str(plan_file), "--format", "mjcf", "--grasp", "99", "--out", str(out))
    assert "does not exist" in cli_error("export", str(plan_file), "--format", "mjcf", "--out",
                                         str(tmp_path / "nowhere" / "x.xml"))
    assert not out.exists() and not list(tmp_path.glob(".*tmp*"))
    broken = tmp_path / "broken.json"
    broken.write_text('{"grasps": 3}')
    assert "is not a plan's JSON" in cli_error("export", str(broken), "--format", "mjcf", "--out", str(out))


@pytest.mark.parametrize("hand_name", ["franka_hand", "allegro_right"])
def test_hands_with_detailed_meshes_export_with_their_meshes(tmp_path, hand_name):
    mug = semgrasp.Object.load()
    hand = semgrasp.Hand.load(hand_name)
    s = semgrasp.simulate(mug, hand)
    g = {"hand": hand_name, "palm_pose": s.palm_pose.tolist(), "start_palm_pose": s.palm_pose.tolist(),
         "dofs": s.dofs.tolist(), "start_dofs": s.dofs.tolist(), "theta_ref": s.dofs.tolist()}
    plan = {"object": "mug", "source": "builtin:mug", "units": "m", "hands": [hand_name], "friction": [0.5],
            "mass": mug.mass, "gravity": [0, 0, -9.81], "grasps": [g]}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    out = tmp_path / "scene.xml"
    cli("export", str(tmp_path / "plan.json"), "--format", "mjcf", "--out", str(out))
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
    mujoco.mj_kinematics(m, d)
    for name, pose in zip(hand.links, hand.fk(s.dofs, s.palm_pose)):
        b = m.body(name).id
        np.testing.assert_allclose(d.xpos[b], pose[:3, 3], atol=1e-6, err_msg=name)
        np.testing.assert_allclose(d.xmat[b].reshape(3, 3), pose[:3, :3], atol=1e-6, err_msg=name)
    visual = [i for i in range(m.ngeom) if m.geom_group[i] == 1]
    assert visual and all(m.geom_contype[i] == 0 and m.geom_conaffinity[i] == 0 for i in visual)
    # The mesh geoms' vertices are the description's, placed by the link poses.
    assert m.nmeshvert > 1000


def test_a_database_object_exports_its_stored_grasp(tmp_path):
    db = tmp_path / "objects.db"
    mug = DATA / "objects" / "ycb_025_mug" / "textured.obj"
    cli("db", "add", str(mug), "--db", str(db), "--name", "mug", "--mass", "0.118")
    cli("plan", "--db", str(db), "--object", "mug", "--candidates", "120", "--seed", "3")
    stored = json.loads(cli("db", "export", "mug", "--db", str(db)).stdout)["grasps"][1]
    out = tmp_path / "mug.xml"
    cli("export", "--db", str(db), "--object", "mug", "--grasp", "1", "--format", "mjcf", "--out", str(out))
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
    mujoco.mj_kinematics(m, d)
    hand = semgrasp.Hand.load(stored["hand"])
    assert m.body_mass[m.body("object").id] == pytest.approx(0.118)
    np.testing.assert_allclose(m.key("grasp").ctrl, stored["theta_ref"], atol=1e-12)
    palm = np.array(stored["palm_pose"])
    for name, pose in zip(hand.links, hand.fk(stored["dofs"], palm)):
        np.testing.assert_allclose(d.xpos[m.body(name).id], pose[:3, 3], atol=1e-6, err_msg=name)


def test_a_four_bar_gripper_s_scene_keeps_its_linkage_and_its_grip_in_mujoco(tmp_path):
    """Regression: the Robotiq 2F-85's MJCF dropped every object in MuJoCo. Its URDF links have no
    mass, so the default (soft) joint equalities let the far finger lag by tenths of a radian; its
    inner fingers' own limits [0, 0.88] fought their −1 coupling and opened the grip; and θ_ref,
    beyond the 0.8 rad limit where the grip presses harder than the limit gives, was clamped by
    the control range. Now: ctrl is θ_ref, every coupled joint follows its lead within 0.01 rad
    under the grip, and the soup can stays put (the hold test's 1 cm, 10°)."""
    soup = next((DATA / "objects" / "ycb_005_tomato_soup_can").glob("*.obj"))
    plan = tmp_path / "plan.json"
    plan.write_text(cli("plan", soup, "--hand", "robotiq_2f85", "--mass", "0.349", "--candidates", "600",
                        "--seed", "3", "--max-grasps", "4", "--json").stdout)
    grasps = json.loads(plan.read_text())["grasps"]
    assert grasps
    out = tmp_path / "scene.xml"
    cli("export", plan, "--format", "mjcf", "--out", out)
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
    np.testing.assert_allclose(d.ctrl, grasps[0]["theta_ref"], rtol=0, atol=1e-12)
    obj = m.joint("object")
    adr, vadr = m.jnt_qposadr[obj.id], m.jnt_dofadr[obj.id]
    start = d.qpos[adr:adr + 7].copy()
    lead = m.jnt_qposadr[m.joint("finger_joint").id]
    follows = {"left_inner_finger_joint": -1, "left_inner_knuckle_joint": 1, "right_outer_knuckle_joint": 1,
               "right_inner_knuckle_joint": 1, "right_inner_finger_joint": -1}
    # The grip closes on the object held still for 0.2 s (as the physics check settles), then 1 s free.
    for step in range(600):
        mujoco.mj_step(m, d)
        if step < 100:
            d.qpos[adr:adr + 7] = start
            d.qvel[vadr:vadr + 6] = 0
    for name, c in follows.items():
        q = d.qpos[m.jnt_qposadr[m.joint(name).id]]
        assert abs(q - c * d.qpos[lead]) < 0.01, f"{name} at {q:.4f}, its lead at {d.qpos[lead]:.4f}"
    moved = np.linalg.norm(d.qpos[adr:adr + 3] - start[:3])
    turned = 2 * np.degrees(np.arccos(min(1.0, abs(d.qpos[adr + 3]))))
    assert moved < 0.01 and turned < 10, f"the can moved {moved * 1000:.1f} mm, turned {turned:.1f}°"
    # A reference beyond the joint's limit stays the actuator's target.
    beyond = json.loads(plan.read_text())
    beyond["grasps"][0]["theta_ref"] = [1.5]
    plan.write_text(json.dumps(beyond))
    cli("export", plan, "--format", "mjcf", "--out", out)
    m = mujoco.MjModel.from_xml_path(str(out))
    low, high = m.actuator_ctrlrange[0]
    assert low <= 0 and high >= 1.5 and m.key("grasp").ctrl[0] == 1.5

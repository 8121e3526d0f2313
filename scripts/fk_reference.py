#!/usr/bin/env python3
"""Forward-kinematics reference values for the URDF hands in ../shared/data/hands, from an
independent URDF implementation: yourdfpy 0.0.60 (pip install yourdfpy==0.0.60), which follows
the URDF spec including <mimic> (value = multiplier * parent + offset).

For each hand: 4 configurations (seeded, uniform within each actuated joint's limits; mimic
joints follow their parents), and for each the pose of every link relative to the root link as
a row-major 4x4. Meshes are not loaded (load_meshes=False): FK does not depend on them.
Run once: python3 scripts/fk_reference.py > tests/data/fk_reference.json
"""
import json
import sys
import numpy as np
import yourdfpy

HANDS = [
    "allegro_hand_dexurdf/allegro_hand_right.urdf",
    "barrett_bh8_280_dexurdf/bhand_model.urdf",
    "franka_hand/franka_hand.urdf",
    "robotiq_2f85/robotiq_arg2f_85.urdf",
    "schunk_sdh/sdh.urdf",
    "schunk_svh/svh_left.urdf",
    "schunk_svh/svh_right.urdf",
    "schunk_svh_dexurdf/schunk_svh_hand_right.urdf",
    "shadow_hand_dexurdf/shadow_hand_right.urdf",
]


def main(root):
    rng = np.random.default_rng(20261213)
    out = {"how": __doc__.strip(), "hands": []}
    for rel in HANDS:
        robot = yourdfpy.URDF.load(f"{root}/{rel}", load_meshes=False, build_scene_graph=True)
        base = robot.base_link
        actuated = robot.actuated_joint_names
        configs = []
        for _ in range(4):
            q = {}
            for name in actuated:
                j = robot.joint_map[name]
                lo, hi = (j.limit.lower, j.limit.upper) if j.limit is not None and j.limit.lower is not None else (-np.pi, np.pi)
                if j.type == "continuous":
                    lo, hi = -np.pi, np.pi
                q[name] = float(rng.uniform(lo, hi))
            robot.update_cfg(q)
            links = {}
            for link in robot.link_map:
                t = robot.get_transform(link, base)
                links[link] = np.asarray(t).tolist()
            configs.append({"joints": q, "links": links})
        out["hands"].append({"urdf": rel, "root": base, "actuated": list(actuated), "configs": configs})
    json.dump(out, sys.stdout, indent=0)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "../shared/data/hands")

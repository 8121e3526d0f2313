//! `semgrasp query`: resting poses on their table, the whole motion checked, grips for the
//! world gravity, tasks as data, `--explain`, and clear errors.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use semgrasp_core::grasp::hand::builtin;
use serde_json::Value;

#[path = "common/cli.rs"]
mod cli;
#[path = "common/motion.rs"]
mod motion;
use cli::run;
use motion::{floats, lowest};

/// A fresh database in a temporary folder named after `tag` with the YCB soup can (`mesh`)
/// stored as `can`, and an empty scene file beside it.
struct CanDb {
    dir: std::path::PathBuf,
    mesh: std::path::PathBuf,
    db: String,
    empty: String,
}

impl CanDb {
    fn new(tag: &str) -> CanDb {
        let dir = std::env::temp_dir().join(format!("semgrasp-cli-query{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let db = dir.join("q.db").to_str().unwrap().to_string();
        let mesh = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
        assert_eq!(run(&["db", "add", mesh.to_str().unwrap(), "--db", &db, "--name", "can"]).0, 0);
        let empty = dir.join("empty.json");
        std::fs::write(&empty, r#"{"obstacles": []}"#).unwrap();
        CanDb { dir, mesh, db, empty: empty.to_str().unwrap().to_string() }
    }

    /// `plan --db … --object can` with `args`; it must succeed.
    fn plan(&self, args: &[&str]) {
        let (code, _, err) = run(&[&["plan", "--db", &self.db, "--object", "can"], args].concat());
        assert_eq!(code, 0, "{err}");
    }

    /// `query --db … --object can --scene EMPTY --json` with `extra`.
    fn query(&self, extra: &[&str]) -> (i32, String, String) {
        run(&[&["query", "--db", &self.db, "--object", "can", "--scene", &self.empty, "--json"], extra]
            .concat())
    }
}

#[test]
fn a_resting_pose_puts_its_table_under_the_object_and_no_answer_goes_through_it() {
    let can = CanDb::new("-table");
    let (dir, dbs) = (&can.dir, can.db.as_str());
    can.plan(&["--candidates", "300", "--stable-planes"]);
    let q = |extra: &[&str]| {
        let (code, out, err) = can.query(extra);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<Value>(&out).unwrap()
    };
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let planes = serde_json::from_str::<Value>(&run(&["db", "export", "can", "--db", dbs]).1).unwrap()["properties"]
        ["stable_planes"]
        .as_array()
        .unwrap()
        .len();
    assert!(planes >= 3, "the can has its side and two ends: {planes}");
    let stored_grasps = serde_json::from_str::<Value>(&run(&["db", "export", "can", "--db", dbs]).1).unwrap()
        ["grasps"]
        .as_array()
        .unwrap()
        .clone();
    let feasible_on = |rank: &Value, k: usize| {
        let g = stored_grasps.iter().find(|g| g["rank"] == *rank).unwrap();
        g["stable_planes"].as_array().unwrap().contains(&serde_json::json!(k))
    };
    let ranks = |v: &Value, key: &str| -> Vec<u64> {
        v[key].as_array().unwrap().iter().map(|g| g["rank"].as_u64().unwrap()).collect()
    };
    let (mut answered, mut checked_rejections, mut filtered) = (0, 0, 0);
    for k in 0..planes {
        let table_z = 0.8;
        let pose = format!("stable:{k}:0.3@0.5,0.2,{table_z}");
        let v = q(&["--pose", &pose, "--limit", "1000", "--explain"]);
        let stored = v["stored"].as_u64().unwrap() as usize;
        let (ans, rej) = (v["grasps"].as_array().unwrap(), v["rejected"].as_array().unwrap());
        assert_eq!(ans.len() + rej.len(), stored, "plane {k}: with --explain every grasp is told");
        // The same table as a slab in the scene (no resting plane: every grasp checked on it).
        let slab = dir.join(format!("slab{k}.json"));
        std::fs::write(
            &slab,
            serde_json::json!({"obstacles": [{"name": "slab", "shape": {"type": "box", "half_extents": [5, 5, 0.5]},
                "pose": {"translation": [0, 0, table_z - 0.5], "rotation": [1, 0, 0, 0]}}]})
            .to_string(),
        )
        .unwrap();
        let on_slab = {
            let a = ["query", "--db", dbs, "--object", "can", "--scene", slab.to_str().unwrap(), "--json"];
            let mut a = a.to_vec();
            a.extend_from_slice(&["--pose", &pose, "--limit", "1000", "--explain", "--no-table"]);
            let (code, out, err) = run(&a);
            assert_eq!(code, 0, "{err}");
            serde_json::from_str::<Value>(&out).unwrap()
        };
        // Resting on its plane, an answer's grip is the one the planner stored for that plane
        // (`tests/store.rs` checks it against a fresh solve).
        for g in ans {
            let stored = stored_grasps.iter().find(|s| s["rank"] == g["rank"]).unwrap();
            let pg = stored["plane_grips"].as_array().unwrap().iter().find(|p| p["plane"] == k);
            let pg = pg.unwrap_or_else(|| panic!("rank {} has no grip for plane {k}", g["rank"]));
            assert_eq!(g["theta_ref"], pg["theta_ref"], "rank {}", g["rank"]);
            assert_eq!(g["torques"], pg["torques"], "rank {}", g["rank"]);
        }
        for g in ans.iter().chain(on_slab["grasps"].as_array().unwrap()) {
            assert_eq!(g["hand"], "sah_right");
            let low = lowest(&hand, g);
            for (phase, z) in ["grasp", "approach", "closing"].iter().zip(low) {
                assert!(
                    z >= table_z,
                    "plane {k} rank {}: the hand is {:.2} mm into the table at the {phase}",
                    g["rank"],
                    (table_z - z) * 1e3
                );
            }
        }
        // Resting on plane K, only grasps the planner found feasible on it are checked: the
        // answers are the slab's answers feasible on K.
        for r in rej {
            let why = (r["reason"].as_str(), r["obstacle"].as_str());
            if why.0 == Some("filter") {
                assert_eq!(r["filter"], "plane", "{r}");
                assert!(!feasible_on(&r["rank"], k), "{r}: turned down as infeasible on {k}, but it is");
                filtered += 1;
                continue;
            }
            assert!(why == (Some("blocked"), Some("table")) || why.0 == Some("grip"), "{r}");
        }
        let on_k: Vec<u64> =
            ranks(&on_slab, "grasps").into_iter().filter(|r| feasible_on(&serde_json::json!(r), k)).collect();
        assert_eq!(ranks(&v, "grasps"), on_k, "plane {k}");
        // The rejections are real: the phase named comes within the clearance (0.1 mm; the
        // closing samples add at most 1 mm) of the table, up to the brute force's sampling.
        let slab_rej = on_slab["rejected"].as_array().unwrap();
        for r in slab_rej {
            let why = (r["reason"].as_str(), r["obstacle"].as_str());
            assert!(why == (Some("blocked"), Some("slab")) || why.0 == Some("grip"), "{r}");
        }
        let turned: Vec<usize> = slab_rej.iter().map(|r| r["rank"].as_u64().unwrap() as usize).collect();
        let all = q(&["--pose", &pose, "--limit", "1000", "--no-table", "--explain"]);
        let free = all["grasps"].as_array().unwrap();
        // With no table and no obstacle only the grip under this pose's gravity turns grasps
        // down, and those are turned down with the table too.
        for r in all["rejected"].as_array().unwrap() {
            assert_eq!(r["reason"], "grip", "{r}");
            assert!(!ans.iter().any(|g| g["rank"] == r["rank"]), "{r}");
        }
        for g in free.iter().filter(|g| turned.contains(&(g["rank"].as_u64().unwrap() as usize))) {
            let r = slab_rej.iter().find(|r| r["rank"] == g["rank"]).unwrap();
            let i = ["grasp", "approach", "closing"].iter().position(|p| r["phase"] == *p).unwrap();
            let z = lowest(&hand, g)[i];
            assert!(
                z <= table_z + 1.5e-3,
                "plane {k} rank {}: rejected at the {} but {:.2} mm above",
                g["rank"],
                r["phase"],
                (z - table_z) * 1e3
            );
            checked_rejections += 1;
        }
        assert_eq!(free.len() + all["rejected"].as_array().unwrap().len(), stored);
        answered += ans.len();
    }
    assert!(
        answered > 0 && checked_rejections > 0 && filtered > 0,
        "{answered} answered, {checked_rejections} rejections checked, {filtered} infeasible on their plane"
    );
}

#[test]
fn query_answers_from_the_database_and_rejects_bad_input() {
    let can = CanDb::new("");
    let (dir, dbs, empty, mesh) = (&can.dir, can.db.as_str(), can.empty.as_str(), &can.mesh);
    let lid = dir.join("lid.json");
    // The can's top at z ≈ 0.1 m (scanner frame): an "opening" primitive over it.
    std::fs::write(
        &lid,
        r#"{"primitives": [{"name": "lid", "shape": {"type": "cylinder", "radius": 0.05, "half_height": 0.015},
            "pose": {"translation": [-0.009, 0.084, 0.102], "rotation": [1, 0, 0, 0]}, "role": "must_touch", "tag": "opening"}]}"#,
    )
    .unwrap();
    can.plan(&["--candidates", "200"]);
    let q = |extra: &[&str]| can.query(extra);
    let identity = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
    let (code, out, err) = q(&["--pose", identity, "--limit", "1000"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let ans = v["grasps"].as_array().unwrap();
    assert_eq!(
        ans.len(),
        v["stored"].as_u64().unwrap() as usize,
        "no obstacle, the plan's gravity: every grasp answers"
    );
    let eps: Vec<f64> = ans.iter().map(|g| g["epsilon"].as_f64().unwrap()).collect();
    assert!(eps.windows(2).all(|w| w[0] >= w[1]), "sorted by epsilon");
    // With the plan's own gravity (object −z) the recomputed grip is the stored one.
    let export: Value = serde_json::from_str(&run(&["db", "export", "can", "--db", dbs]).1).unwrap();
    let mass = export["mass"].as_f64().unwrap();
    for g in ans {
        let s = export["grasps"].as_array().unwrap().iter().find(|s| s["rank"] == g["rank"]).unwrap();
        for key in ["torques", "theta_ref"] {
            for (a, b) in floats(&g[key]).iter().zip(floats(&s[key])) {
                assert!(
                    (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                    "rank {} {key}: {a} vs stored {b}",
                    g["rank"]
                );
            }
        }
    }
    // Turned on its side (resting on plane 0, no table), gravity is along another object axis:
    // forces, torques and θ_ref are those of the new gravity. The forces hold the weight: they
    // sum to m·g up.
    let (code, out, err) = q(&["--pose", "stable:0@0.5,0.2,0.8", "--no-table", "--limit", "1000"]);
    assert_eq!(code, 0, "{err}");
    let side: Value = serde_json::from_str(&out).unwrap();
    let mut differ = 0;
    for g in side["grasps"].as_array().unwrap() {
        let sum = g["forces"].as_array().unwrap().iter().fold([0.0; 3], |mut s, f| {
            for (k, x) in floats(f).iter().enumerate() {
                s[k] += x;
            }
            s
        });
        let w = mass * 9.81;
        assert!(
            (sum[2] - w).abs() < 0.02 * w && sum[0].hypot(sum[1]) < 0.02 * w,
            "rank {}: Σf = {sum:?}, weight {w}",
            g["rank"]
        );
        let s = export["grasps"].as_array().unwrap().iter().find(|s| s["rank"] == g["rank"]).unwrap();
        differ += usize::from(
            floats(&g["torques"]).iter().zip(floats(&s["torques"])).any(|(a, b)| (a - b).abs() > 1e-4),
        );
    }
    assert!(differ > 0, "the torques of the side pose are the stored ones: not recomputed");
    let (code, _, err) = q(&["--pose", "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"]);
    assert_eq!(code, 1);
    assert!(err.contains("--pose"), "{err}");
    let (code, _, err) = q(&["--pose", "stable:99@0,0,0"]);
    assert_eq!(code, 1);
    assert!(err.contains("no stable plane 99") && err.contains("stable planes are 0 to"), "{err}");
    // Issue 23, rows 3 and 13: the documented `--regrasp K,L` form is accepted, and a plane
    // the object does not have is an error, not an empty answer.
    let (code, _, err) = q(&["--pose", "stable:0@0,0,0", "--regrasp", "0,1"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = q(&["--pose", "stable:0@0,0,0", "--regrasp", "0,999"]);
    assert_eq!(code, 1);
    assert!(err.contains("--regrasp 0,999") && err.contains("no stable plane 999"), "{err}");
    let (code, _, err) = q(&["--pose", "stable:0@0,0,0", "--task", "juggle"]);
    assert_eq!(code, 1);
    assert!(err.contains("juggle") && err.contains("pour"), "{err}");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"obstacles": [{"name": "b", "shape": {"type": "box", "half_extents": [1, 1]}, "pose": {"translation": [0,0,0], "rotation": [1,0,0,0]}}]}"#).unwrap();
    let (code, _, err) = run(&[
        "query",
        "--db",
        dbs,
        "--object",
        "can",
        "--pose",
        "stable:0@0,0,0",
        "--scene",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("bad.json"), "{err}");
    let (code, _, err) =
        run(&["query", "--db", dbs, "--object", "nothing", "--pose", "stable:0@0,0,0", "--scene", empty]);
    assert_eq!(code, 1);
    assert!(err.contains("nothing"), "{err}");
    // A task that avoids the lid's tag answers fewer grasps (the primitive is must-touch: the
    // plan below is made under it, so every grasp touches the opening).
    let (code, _, err) = run(&["db", "remove", "can", "--db", dbs]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[
        "db",
        "add",
        mesh.to_str().unwrap(),
        "--db",
        dbs,
        "--name",
        "can",
        "--annotations",
        lid.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&["plan", "--db", dbs, "--object", "can", "--candidates", "200"]);
    assert_eq!(code, 0, "{err}");
    let count = |extra: &[&str]| {
        let mut a = vec!["--pose", identity, "--limit", "1000"];
        a.extend_from_slice(extra);
        let (code, out, err) = q(&a);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<Value>(&out).unwrap()["grasps"].as_array().unwrap().len()
    };
    let with = count(&[]);
    assert!(with > 0);
    assert_eq!(
        count(&["--task", "pour"]),
        0,
        "every grasp touches the must-touch opening, so pouring allows none"
    );
    // Tasks as data: a file's task touching the opening keeps them all; the database's own
    // tasks can be replaced, and a broken file is an error naming it.
    let tasks = dir.join("tasks.json");
    std::fs::write(
        &tasks,
        r#"{"tasks": [{"name": "open", "touch": ["opening"]}, {"name": "pick", "touch": ["body"]}]}"#,
    )
    .unwrap();
    let ts = tasks.to_str().unwrap();
    assert_eq!(count(&["--tasks", ts, "--task", "open"]), with);
    let (code, _, err) = q(&["--pose", identity, "--tasks", ts, "--task", "pick"]);
    assert_eq!(code, 1);
    assert!(err.contains("body") && err.contains("no primitive"), "{err}");
    let (code, _, err) = q(&["--pose", identity, "--tasks", ts, "--task", "pour"]);
    assert_eq!(code, 1, "the file replaces the database's tasks");
    assert!(err.contains("known: open, pick"), "{err}");
    let (code, out, err) = run(&["db", "tasks", "--db", dbs]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("pour: avoid [opening]") && out.contains("handover: avoid [handle]"), "{out}");
    std::fs::write(&tasks, r#"{"tasks": [{"name": "pour", "avoid": []}]}"#).unwrap();
    assert_eq!(run(&["db", "tasks", "--db", dbs, "--set", ts]).0, 0);
    assert_eq!(count(&["--task", "pour"]), with, "pour no longer avoids the opening");
    std::fs::write(&tasks, r#"{"tasks": [{"name": "pour", "avoid": ["x"], "touch": ["x"]}]}"#).unwrap();
    let (code, _, err) = run(&["db", "tasks", "--db", dbs, "--set", ts]);
    assert_eq!(code, 1);
    assert!(err.contains("tasks.json") && err.contains("both avoids and touches"), "{err}");
}

#[test]
fn a_bimanual_runs_answers_name_the_half_each_grasp_holds() {
    let can = CanDb::new("-half");
    can.plan(&["--candidates", "1000", "--seed", "3", "--bimanual"]);
    let identity = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
    let (code, out, err) = can.query(&["--pose", identity, "--no-table", "--limit", "1000"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let answers = v["grasps"].as_array().unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for g in answers {
        // As they were planned.
        seen.insert(cli::checked_half(g));
    }
    assert_eq!(seen.len(), 2, "answers on both halves: {answers:?}");
    let _ = std::fs::remove_dir_all(&can.dir);
}

//! `semgrasp query`: poses, scenes and tasks from the command line, and clear errors.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use serde_json::Value;

#[path = "common/cli.rs"]
mod cli;
use cli::run;

#[test]
fn query_answers_from_the_database_and_rejects_bad_input() {
    let dir = std::env::temp_dir().join(format!("semgrasp-cli-query-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("q.db");
    let dbs = db.to_str().unwrap();
    let mesh = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let lid = dir.join("lid.json");
    // The can's top at z ≈ 0.1 m (scanner frame): an "opening" primitive over it.
    std::fs::write(
        &lid,
        r#"{"primitives": [{"name": "lid", "shape": {"type": "cylinder", "radius": 0.05, "half_height": 0.015},
            "pose": {"translation": [-0.009, 0.084, 0.102], "rotation": [1, 0, 0, 0]}, "role": "must_touch", "tag": "opening"}]}"#,
    )
    .unwrap();
    assert_eq!(run(&["db", "add", mesh.to_str().unwrap(), "--db", dbs, "--name", "can"]).0, 0);
    let (code, _, err) =
        run(&["plan", "--db", dbs, "--object", "can", "--candidates", "200", "--stable-planes"]);
    assert_eq!(code, 0, "{err}");
    let empty = dir.join("empty.json");
    std::fs::write(&empty, r#"{"obstacles": []}"#).unwrap();
    let q = |extra: &[&str]| {
        let mut a =
            vec!["query", "--db", dbs, "--object", "can", "--scene", empty.to_str().unwrap(), "--json"];
        a.extend_from_slice(extra);
        run(&a)
    };
    let (code, out, err) = q(&["--pose", "stable:0@0.5,0.2,0.8", "--limit", "1000"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let all = v["grasps"].as_array().unwrap().len();
    assert_eq!(all, v["stored"].as_u64().unwrap() as usize, "no obstacle: every grasp answers");
    // The world palm pose is the stored one moved by the pose; sorted by epsilon.
    let eps: Vec<f64> =
        v["grasps"].as_array().unwrap().iter().map(|g| g["epsilon"].as_f64().unwrap()).collect();
    assert!(eps.windows(2).all(|w| w[0] >= w[1]));
    // Forces hold the weight under world gravity: they sum to +m·g·z (up).
    let g0 = &v["grasps"][0];
    let fz: f64 = g0["forces"].as_array().unwrap().iter().map(|f| f[2].as_f64().unwrap()).sum();
    assert!(fz > 0.0, "forces push up: {fz}");
    // A 4×4 identity pose is accepted; a bad one is an error naming the option.
    let (code, _, _) = q(&["--pose", "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"]);
    assert_eq!(code, 0);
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
    let (code, _, err) = run(&[
        "query",
        "--db",
        dbs,
        "--object",
        "nothing",
        "--pose",
        "stable:0@0,0,0",
        "--scene",
        empty.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("nothing"), "{err}");
    // A task that avoids the lid's tag answers fewer grasps (the primitive must-touch was not
    // planned under: these grasps were planned before the annotation existed).
    let (code, _, err) = run(&["db", "remove", "can", "--db", dbs]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        run(&[
            "db",
            "add",
            mesh.to_str().unwrap(),
            "--db",
            dbs,
            "--name",
            "can",
            "--annotations",
            lid.to_str().unwrap()
        ])
        .0,
        0
    );
    let (code, _, err) = run(&["plan", "--db", dbs, "--object", "can", "--candidates", "200"]);
    assert_eq!(code, 0, "{err}");
    let (_, out, _) = q(&["--pose", "stable:0@0,0,0", "--limit", "1000"]);
    let with: usize = serde_json::from_str::<Value>(&out).unwrap()["grasps"].as_array().unwrap().len();
    let (_, out, _) = q(&["--pose", "stable:0@0,0,0", "--limit", "1000", "--task", "pour"]);
    let pour: usize = serde_json::from_str::<Value>(&out).unwrap()["grasps"].as_array().unwrap().len();
    assert!(with > 0 && pour < with, "pour keeps {pour} of {with} (all touch the opening: none may remain)");
    assert_eq!(pour, 0, "every grasp touches the must-touch opening, so pouring allows none");
}

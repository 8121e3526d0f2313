//! Stable planes the teacher models by hand, through the files and the command line: an
//! annotation file's `stable_planes` (a new resting pose and an edit of a computed one) are used
//! by `plan --annotations` — its grasps feasible on the new plane never reach through that
//! plane's table (brute force over the hand's motion) — stored by `db add`, exported by
//! `db export` (and read back as an annotation file), planned by `plan --db`, and answered by
//! `query --pose stable:K` on a table under the new plane. Bad planes are refused naming the
//! file and the plane.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Point3, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::semantics::{LoadOptions, ObjectModel, annotation};
use serde_json::{Value, json};

#[path = "common/cli.rs"]
mod cli;
#[path = "common/motion.rs"]
mod motion;
use cli::run;
use motion::lowest_by;

/// The point where the plane of outward normal `n` supports the object: its centre of mass
/// projected onto the plane through the farthest vertex along `n` (brute force over the mesh).
fn support(m: &ObjectModel, n: &Vector3<f64>) -> Point3<f64> {
    let n = n.normalize();
    let far = m.mesh.positions.iter().map(|v| n.dot(&v.coords)).fold(f64::MIN, f64::max);
    let c = m.properties.center_of_mass;
    c + n * (far - n.dot(&c.coords))
}

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

#[test]
fn manual_stable_planes_are_planned_stored_exported_and_queried() {
    let dir = std::env::temp_dir().join(format!("semgrasp-manual-planes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mesh = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let model = ObjectModel::load(&mesh, &LoadOptions::default()).unwrap();
    let computed = &model.properties.stable_planes;
    let k_new = computed.len();
    // A new pose: the can leaning on its bottom rim at 45° (as a fixture would hold it), and an
    // edit: the most probable plane tilted by 4°.
    let lean = Vector3::new(1.0, 0.0, -1.0).normalize();
    let base = computed[0].normal;
    let axis = base.cross(&Vector3::x()).try_normalize(1e-9).unwrap_or_else(Vector3::y);
    let tilted =
        nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 4f64.to_radians())
            * base;
    let file = |lean_point: Point3<f64>| {
        json!({"primitives": [], "stable_planes": [
            {"name": "leaning", "normal": [lean.x, lean.y, lean.z], "point": [lean_point.x, lean_point.y, lean_point.z]},
            {"name": "tilted", "normal": [tilted.x, tilted.y, tilted.z],
             "point": <[f64; 3]>::from(support(&model, &tilted)), "replaces": 0},
        ]})
    };
    let ann = dir.join("planes.json");
    std::fs::write(&ann, file(support(&model, &lean)).to_string()).unwrap();
    let (mesh_s, ann_s) = (mesh.to_str().unwrap(), ann.to_str().unwrap());

    // plan --annotations: the planes are the plan's, and its grasps on the new one clear its table.
    let (code, out, err) = run(&[
        "plan",
        mesh_s,
        "--annotations",
        ann_s,
        "--stable-planes",
        "--candidates",
        "600",
        "--seed",
        "3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let plan: Value = serde_json::from_str(&out).unwrap();
    let planes = plan["stable_planes"].as_array().unwrap();
    assert_eq!(planes.len(), k_new + 1);
    assert_eq!(planes[k_new]["manual"], "leaning");
    assert_eq!(planes[0]["manual"], "tilted");
    assert!((v3(&planes[0]["normal"]) - tilted).norm() < 1e-12);
    assert_eq!(
        planes[0]["probability"].as_f64().unwrap(),
        computed[0].probability,
        "an edit keeps its probability"
    );
    assert_eq!(planes[1]["manual"], Value::Null);
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let p_lean = support(&model, &lean);
    let (mut on_lean, mut off_lean) = (0, 0);
    for g in plan["grasps"].as_array().unwrap() {
        let feasible: Vec<u64> =
            g["stable_planes"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
        if !feasible.contains(&(k_new as u64)) {
            off_lean += 1;
            continue;
        }
        on_lean += 1;
        // Height above the leaning table (the object's side of the plane is below it).
        let low = lowest_by(&hand, g, |p| lean.dot(&(p_lean - p)));
        for (phase, h) in ["grasp", "approach", "closing"].iter().zip(low) {
            assert!(
                h > -1e-4,
                "a grasp on the leaning plane is {:.2} mm into its table at the {phase}",
                -h * 1e3
            );
        }
    }
    assert!(on_lean > 0, "no grasp is feasible on the leaning plane");
    assert!(off_lean > 0, "the leaning plane's table rules no grasp out");

    // db add stores them, db export gives them back (and as an annotation file again).
    let db = dir.join("planes.db");
    let dbs = db.to_str().unwrap();
    let (code, out, err) = run(&["db", "add", mesh_s, "--db", dbs, "--name", "can", "--annotations", ann_s]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("(2 by hand)"), "{out}");
    let export = || serde_json::from_str::<Value>(&run(&["db", "export", "can", "--db", dbs]).1).unwrap();
    let e = export();
    let manual = e["manual_planes"].as_array().unwrap();
    assert_eq!(manual.iter().map(|p| p["name"].as_str().unwrap()).collect::<Vec<_>>(), ["leaning", "tilted"]);
    assert_eq!(manual[1]["replaces"], 0);
    assert_eq!(e["stable_planes"].as_array().unwrap().len(), k_new + 1);
    assert!((v3(&e["stable_planes"][k_new]["normal"]) - lean).norm() < 1e-12);
    let again =
        annotation::parse(&json!({"stable_planes": manual}).to_string(), dir.join("x.json").as_path())
            .unwrap();
    let original = annotation::parse(&std::fs::read_to_string(&ann).unwrap(), &ann).unwrap();
    assert_eq!(again.planes.len(), 2);
    for (a, b) in again.planes.iter().zip(&original.planes) {
        assert_eq!((&a.name, a.replaces), (&b.name, b.replaces));
        assert!((a.normal - b.normal).norm() < 1e-15 && (a.point - b.point).norm() < 1e-12);
    }

    // plan --db plans on them; query stands the can on the leaning plane on a table.
    let (code, _, err) =
        run(&["plan", "--db", dbs, "--object", "can", "--candidates", "600", "--stable-planes"]);
    assert_eq!(code, 0, "{err}");
    let stored = export()["grasps"].as_array().unwrap().clone();
    assert!(stored.iter().any(|g| g["stable_planes"].as_array().unwrap().contains(&json!(k_new))));
    let empty = dir.join("empty.json");
    std::fs::write(&empty, r#"{"obstacles": []}"#).unwrap();
    let table_z = 0.75;
    let pose = format!("stable:{k_new}:0.5@0.4,-0.1,{table_z}");
    let query = |pose: &str| {
        let scene = empty.to_str().unwrap();
        run(&[
            "query", "--db", dbs, "--object", "can", "--scene", scene, "--pose", pose, "--limit", "1000",
            "--json",
        ])
    };
    let (code, out, err) = query(&pose);
    assert_eq!(code, 0, "{err}");
    let answers: Value = serde_json::from_str(&out).unwrap();
    let answered = answers["grasps"].as_array().unwrap();
    assert!(!answered.is_empty(), "no grasp answers on the leaning plane");
    for g in answered {
        for (phase, z) in ["grasp", "approach", "closing"].iter().zip(motion::lowest(&hand, g)) {
            assert!(
                z >= table_z,
                "rank {}: {:.2} mm into the table at the {phase}",
                g["rank"],
                (table_z - z) * 1e3
            );
        }
    }
    let (code, _, err) = query(&format!("stable:{}@0,0,0", k_new + 1));
    assert_eq!(code, 1);
    assert!(err.contains(&format!("0 to {k_new}")), "{err}");

    // The object's annotation file comes back from the database, and a new one replaces it.
    let (code, out, err) = run(&["db", "export", "can", "--db", dbs, "--format", "annotations"]);
    assert_eq!(code, 0, "{err}");
    let back = annotation::parse(&out, &dir.join("export.json")).unwrap();
    assert_eq!(back.planes.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(), ["leaning", "tilted"]);
    let only = dir.join("only.json");
    let mut one = file(support(&model, &lean));
    one["stable_planes"].as_array_mut().unwrap().truncate(1);
    std::fs::write(&only, one.to_string()).unwrap();
    let (code, _, err) =
        run(&["db", "annotate", "can", "--db", dbs, "--annotations", only.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(export()["manual_planes"].as_array().unwrap().len(), 1);
    assert_eq!(export()["stable_planes"].as_array().unwrap().len(), k_new + 1);

    // Bad planes: named with the file; nothing is added or changed.
    let off = support(&model, &lean) - lean * 0.005;
    std::fs::write(&ann, file(off).to_string()).unwrap();
    let (code, _, err) = run(&["plan", mesh_s, "--annotations", ann_s, "--candidates", "10"]);
    assert_eq!(code, 1);
    assert!(err.contains("planes.json") && err.contains("leaning") && err.contains("-5.00 mm"), "{err}");
    let (code, _, err) = run(&["db", "add", mesh_s, "--db", dbs, "--name", "can2", "--annotations", ann_s]);
    assert_eq!(code, 1, "{err}");
    assert!(!run(&["db", "list", "--db", dbs]).1.contains("can2"));
    let (code, _, err) = run(&["db", "annotate", "can", "--db", dbs, "--annotations", ann_s]);
    assert_eq!(code, 1);
    assert!(err.contains("planes.json") && err.contains("leaning"), "{err}");
    assert_eq!(export()["manual_planes"].as_array().unwrap().len(), 1, "the stored planes are as they were");
    let mut bad = file(support(&model, &lean));
    bad["stable_planes"][1]["replaces"] = json!(99);
    std::fs::write(&ann, bad.to_string()).unwrap();
    let (code, _, err) = run(&["plan", mesh_s, "--annotations", ann_s, "--candidates", "10"]);
    assert_eq!(code, 1);
    assert!(err.contains("planes.json") && err.contains("replaces plane 99"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

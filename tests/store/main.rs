//! The object database: bit-exact round trips, atomic grasp-set replacement, concurrent
//! reading, clear errors on foreign, corrupt and newer files (nothing written), and a batch run
//! killed with SIGKILL at random moments. What a robot reads back (the query among obstacles,
//! the first schema's files, hands from the database alone) is in [`robot`].
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use semgrasp_store::grasps::NewRun;
use semgrasp_store::record::properties;
use semgrasp_store::{Store, StoreError};
use std::path::{Path, PathBuf};

#[path = "../common/cli.rs"]
mod cli;
mod robot;

pub(crate) fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("semgrasp-store-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub(crate) fn mesh_path(name: &str) -> PathBuf {
    semgrasp_testdata::require(&format!("objects/{name}/textured.obj"))
}

pub(crate) fn load(path: &Path) -> ObjectModel {
    ObjectModel::load(path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap()
}

fn lid() -> Annotation {
    Annotation {
        name: "lid".into(),
        shape: PrimitiveShape::Cylinder { radius: 0.04, half_height: 0.01 },
        pose: Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.1, 0.2, 0.3)),
        ),
        role: Role::Obstacle,
        tag: "opening".into(),
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn objects_and_grasps_round_trip_bit_exact_and_a_new_set_replaces_the_old() {
    let dir = temp("roundtrip");
    let db = dir.join("objects.db");
    let path = mesh_path("ycb_005_tomato_soup_can");
    let m = load(&path);
    let po = PlanObject::new("can", &m, &DecomposeOptions::default()).unwrap();
    let mut store = Store::open(&db).unwrap();
    store.add_object("can", &m, &path, Some(&po.decomposition), &[lid()]).unwrap();
    assert!(matches!(store.add_object("can", &m, &path, None, &[]), Err(StoreError::Exists(_))));
    let o = store.object("can").unwrap();
    assert_eq!(o.mesh.triangles, m.mesh.triangles);
    let flat = |ps: &[nalgebra::Point3<f64>]| ps.iter().flat_map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>();
    assert_eq!(bits(&flat(&o.mesh.positions)), bits(&flat(&m.mesh.positions)));
    assert_eq!(o.mesh.uvs, m.mesh.uvs);
    assert_eq!(o.mesh.normals.len(), m.mesh.normals.len());
    assert!(
        o.mesh.normals.iter().zip(&m.mesh.normals).all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits))
    );
    // Properties (serde JSON with exact float round trips): compared through their bits.
    let want = serde_json::to_value(properties(&m)).unwrap();
    assert_eq!(serde_json::to_value(&o.properties).unwrap(), want);
    assert_eq!(o.properties.center_of_mass[0].to_bits(), m.properties.center_of_mass.x.to_bits());
    assert_eq!(o.mass.to_bits(), m.properties.mass.to_bits());
    assert_eq!(o.annotations, vec![lid()]);
    let tex = std::fs::read(m.mesh.texture_path().unwrap()).unwrap();
    assert_eq!(o.texture.as_ref().unwrap().1, tex, "the texture file's bytes");
    let sq = o.superquadrics.as_ref().unwrap();
    assert_eq!(sq.parts.len(), po.decomposition.parts.len());
    assert_eq!(sq.nodes.len(), po.decomposition.nodes.len());
    assert_eq!(sq.parts[0].size.map(f64::to_bits), po.decomposition.parts[0].sq.size.map(f64::to_bits));
    assert_eq!(sq.nodes[0].two_way.to_bits(), po.decomposition.nodes[0].fit.two_way().to_bits());

    // Grasps.
    let hands = vec![PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let problem = Problem {
        object: &po,
        hands: &hands,
        annotations: &[],
        options: PlanOptions { candidates: 96, stable_planes: true, ..Default::default() },
    };
    let r = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    assert!(r.grasps.len() > 5);
    let run = NewRun {
        params: serde_json::json!({"candidates": 96}),
        seed: 1,
        constraints: serde_json::json!({"primitives": []}),
        started: 1.5,
        seconds: r.seconds,
        candidates: r.candidates,
        force_closure: r.force_closure,
        stats: serde_json::json!({}),
    };
    store.replace_grasps("can", &run, &[&hands[0].hand], &r.grasps).unwrap();
    let (stored_run, got) = store.grasps("can").unwrap().unwrap();
    assert_eq!(stored_run.candidates, r.candidates);
    assert_eq!(got.len(), r.grasps.len());
    for (g, s) in r.grasps.iter().zip(&got) {
        assert_eq!(s.palm_pose, g.palm_pose);
        assert_eq!(s.start_pose, g.start_pose);
        assert_eq!(bits(&s.dofs), bits(&g.dofs));
        assert_eq!(bits(&s.start_dofs), bits(&g.start_dofs));
        assert_eq!(bits(&s.theta_ref), bits(&g.theta_ref));
        assert_eq!(bits(&s.torques), bits(&g.torques));
        assert_eq!(s.forces, g.forces);
        assert_eq!(s.epsilon.to_bits(), g.epsilon.to_bits());
        assert_eq!(s.epsilon_upper.to_bits(), g.epsilon_upper.to_bits());
        assert_eq!(s.volume.to_bits(), g.volume.to_bits());
        assert_eq!(s.approach, g.approach);
        assert_eq!(s.stable_planes, g.stable_planes);
        assert_eq!(s.regrasp_pairs, g.regrasp_pairs);
        assert_eq!(s.preshape, g.preshape);
        assert_eq!(s.contacts.len(), g.contacts.len());
        for (a, b) in s.contacts.iter().zip(&g.contacts) {
            assert_eq!(a.point, b.point);
            assert_eq!(a.normal, b.normal);
            assert_eq!(a.link, hands[0].hand.links[b.link].name);
        }
        assert_eq!(s.plane_grips, g.plane_grips, "plane grips come back bit for bit");
    }
    // Each grip stored per feasible plane is the one the query solves for the object resting
    // there (solved again here from the stored record: forces to 1 µN, θ_ref to 1e-9 rad).
    let mut compared = 0;
    for s in &got {
        assert!(s.plane_grips.len() <= s.stable_planes.len());
        for pg in &s.plane_grips {
            assert!(s.stable_planes.contains(&pg.plane));
            // Along the plane's normal; on the grasp's own resting pose along that pose's (a
            // rolling family's member: the plane's normal turned by its roll).
            let n = match s.rest {
                Some((k, roll)) if k == pg.plane => {
                    po.rests.iter().find(|r| r.plane == k && r.roll == roll).unwrap().normal.normalize()
                }
                _ => po.stable_planes[pg.plane].normal.normalize(),
            };
            assert!(
                (nalgebra::Vector3::from(pg.gravity) - n * 9.81).norm() < 1e-12,
                "gravity along the resting pose's table normal"
            );
            let fresh = semgrasp_core::grasp::query::regrip::regrip(
                &hands[0].hand,
                s,
                &nalgebra::Vector3::from(pg.gravity),
                pg.mass,
                nalgebra::Point3::from(pg.center_of_mass),
                pg.friction,
            )
            .unwrap();
            for (a, b) in fresh.grip.forces.iter().zip(&pg.forces) {
                assert!(
                    (nalgebra::Vector3::from(*a) - nalgebra::Vector3::from(*b)).norm() < 1e-6,
                    "{a:?} vs {b:?}"
                );
            }
            for (a, b) in fresh.theta_ref.iter().zip(&pg.theta_ref) {
                assert!((a - b).abs() < 1e-9);
            }
            compared += 1;
        }
    }
    assert!(compared > 5, "{compared} plane grips compared");
    // A second set replaces the first whole.
    store.replace_grasps("can", &run, &[&hands[0].hand], &r.grasps[..3]).unwrap();
    assert_eq!(store.grasps("can").unwrap().unwrap().1.len(), 3);
    assert_eq!(store.integrity_check().unwrap(), "ok");
    // A reader reads while a writer holds an open write transaction (WAL).
    let reader = Store::open_read_only(&db).unwrap();
    let writer = rusqlite::Connection::open(&db).unwrap();
    writer.execute_batch("BEGIN IMMEDIATE; DELETE FROM contacts;").unwrap();
    assert_eq!(reader.grasps("can").unwrap().unwrap().1.len(), 3);
    assert_eq!(reader.grasps("can").unwrap().unwrap().1[0].contacts.len(), r.grasps[0].contacts.len());
    writer.execute_batch("ROLLBACK").unwrap();
    // Removing the object removes everything of it.
    store.remove_object("can").unwrap();
    assert!(matches!(store.object("can"), Err(StoreError::NoObject(_))));
    assert!(store.objects().unwrap().is_empty());
}

#[test]
fn foreign_corrupt_and_newer_files_are_errors_and_stay_untouched() {
    let dir = temp("bad");
    // Random bytes.
    let junk = dir.join("junk.db");
    std::fs::write(&junk, vec![0x5a; 8192]).unwrap();
    let e = Store::open(&junk).unwrap_err();
    assert!(matches!(e, StoreError::Corrupt(_)), "{e}");
    assert_eq!(std::fs::read(&junk).unwrap(), vec![0x5a; 8192]);
    // Another program's SQLite database.
    let foreign = dir.join("foreign.db");
    rusqlite::Connection::open(&foreign)
        .unwrap()
        .execute_batch("CREATE TABLE t (x); INSERT INTO t VALUES (1);")
        .unwrap();
    let before = std::fs::read(&foreign).unwrap();
    let e = Store::open(&foreign).unwrap_err();
    assert!(matches!(e, StoreError::Foreign(_)), "{e}");
    assert_eq!(std::fs::read(&foreign).unwrap(), before);
    // A semgrasp database from a newer schema.
    let newer = dir.join("newer.db");
    drop(Store::open(&newer).unwrap());
    rusqlite::Connection::open(&newer).unwrap().pragma_update(None, "user_version", 99).unwrap();
    let before = std::fs::read(&newer).unwrap();
    let e = Store::open(&newer).unwrap_err();
    assert!(matches!(e, StoreError::NewerSchema { found: 99, .. }), "{e}");
    assert!(e.to_string().contains("99"));
    assert_eq!(std::fs::read(&newer).unwrap(), before);
    // The CLI names the file.
    let (code, _, err) = cli::run(&["db", "list", "--db", junk.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("junk.db"), "{err}");
    let (code, _, err) = cli::run(&["db", "show", "nothing", "--db", newer.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("newer.db") && err.contains("99"), "{err}");
    let missing = dir.join("missing.db");
    let (code, _, err) = cli::run(&["db", "list", "--db", missing.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("missing.db"), "{err}");
    assert!(!missing.exists(), "a read must not create the file");
}

#[test]
fn a_batch_killed_at_random_moments_leaves_whole_grasp_sets_and_the_rerun_completes() {
    let dir = temp("kill");
    let db = dir.join("batch.db");
    let dbs = db.to_str().unwrap();
    for name in ["ycb_005_tomato_soup_can", "ycb_025_mug", "ycb_003_cracker_box"] {
        let p = mesh_path(name);
        let (code, _, err) = cli::run(&["db", "add", p.to_str().unwrap(), "--db", dbs]);
        assert_eq!(code, 0, "{err}");
    }
    let bin = env!("CARGO_BIN_EXE_semgrasp");
    let mut seed = 0x9e37_79b9_u64;
    let mut kills = 0;
    for round in 0..30 {
        // A new budget each round, so every round has work to do; large enough that the
        // three objects take longer than the longest wait (about 2 s at 1 ms per candidate),
        // so kills land before, during and between the objects' writes.
        let candidates = (600 + round).to_string();
        let mut child = std::process::Command::new(bin)
            .args(["plan", "--db", dbs, "--all", "--candidates", &candidates, "--threads", "1"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let wait = std::time::Duration::from_millis(50 + (seed >> 33) % 1800);
        std::thread::sleep(wait);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            kills += 1;
        }
        child.wait().unwrap();
        let store = Store::open_read_only(&db).unwrap();
        assert_eq!(store.integrity_check().unwrap(), "ok", "round {round}");
        for o in store.objects().unwrap() {
            if let Some((run, grasps)) = store.grasps(&o.name).unwrap() {
                // One run's whole set: ranks 0..n, as many as the run kept.
                assert!(grasps.iter().enumerate().all(|(i, g)| g.rank == i), "round {round}: {}", o.name);
                assert_eq!(
                    run.stats["kept"].as_u64().unwrap() as usize,
                    grasps.len(),
                    "round {round}: {}",
                    o.name
                );
            }
        }
    }
    assert!(kills >= 20, "only {kills} runs were killed mid-way");
    let (code, out, err) = cli::run(&["plan", "--db", dbs, "--all", "--candidates", "63", "--threads", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("planned"), "{out}");
    let (code, out, _) = cli::run(&["plan", "--db", dbs, "--all", "--candidates", "63", "--threads", "1"]);
    assert_eq!(code, 0);
    assert!(out.contains("planned 0 objects, 3 already current"), "{out}");
}

#[test]
fn export_json_round_trips_every_float() {
    let dir = temp("export");
    let db = dir.join("e.db");
    let p = mesh_path("ycb_025_mug");
    let (code, _, err) =
        cli::run(&["db", "add", p.to_str().unwrap(), "--db", db.to_str().unwrap(), "--name", "mug"]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = cli::run(&["db", "export", "mug", "--db", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let o = Store::open_read_only(&db).unwrap().object("mug").unwrap();
    let pos = v["mesh"]["positions"].as_array().unwrap();
    assert_eq!(pos.len(), o.mesh.positions.len());
    for (j, p) in pos.iter().zip(&o.mesh.positions) {
        let x: Vec<f64> = j.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(bits(&x), bits(&[p.x, p.y, p.z]));
    }
    assert_eq!(v["properties"], serde_json::to_value(&o.properties).unwrap());
    assert_eq!(v["mass"].as_f64().unwrap().to_bits(), o.mass.to_bits());
    assert!(v["texture"]["base64"].as_str().unwrap().len() >= o.texture.as_ref().unwrap().1.len() * 4 / 3);
}

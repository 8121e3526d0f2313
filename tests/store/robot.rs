//! What a robot reads back from the object database: the query among obstacles, a database
//! of the first schema, hands restored from the database alone, and their proxies read from it.

use super::{load, mesh_path, temp};
use nalgebra::{Isometry3, Translation3, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_store::Store;
use semgrasp_store::grasps::NewRun;
use std::path::Path;

#[test]
fn a_wall_beside_the_can_removes_exactly_the_grasps_whose_hand_would_hit_it() {
    use semgrasp_core::grasp::hand::kinematics::link_poses;
    use semgrasp_core::grasp::query::{Query, answer};
    use semgrasp_core::grasp::sim::{HandBody, Obstacle};
    let dir = temp("query");
    let db = dir.join("q.db");
    let path = mesh_path("ycb_005_tomato_soup_can");
    let m = load(&path);
    let po = PlanObject::new("can", &m, &DecomposeOptions::default()).unwrap();
    let sah = builtin::load("sah_right", &Default::default()).unwrap();
    let hands = vec![PlanHand::new(sah).unwrap()];
    let problem = Problem {
        object: &po,
        hands: &hands,
        annotations: &[],
        options: PlanOptions { candidates: 400, ..Default::default() },
    };
    let r = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    let mut store = Store::open(&db).unwrap();
    store.add_object("can", &m, &path, None, &[]).unwrap();
    let run = NewRun {
        params: serde_json::json!({}),
        seed: 1,
        constraints: serde_json::json!({}),
        started: 0.0,
        seconds: 0.0,
        candidates: r.candidates,
        force_closure: r.force_closure,
        stats: serde_json::json!({}),
    };
    store.replace_grasps("can", &run, &[&hands[0].hand], &r.grasps).unwrap();
    let (_, grasps) = store.grasps("can").unwrap().unwrap();
    // The hand comes back from the database's own copy of its files.
    let hand = store.load_hand(&grasps[0].hand_hash, &dir.join("hands")).unwrap();
    let body = HandBody::new(&hand).unwrap();
    // A 1 cm wall 5.5 cm beside the can (+x), object frame = world.
    let xs = m.mesh.positions.iter().map(|p| p.x);
    let x_max = xs.fold(f64::NEG_INFINITY, f64::max);
    let c = m.properties.center_of_mass;
    let (wx, half) = (x_max + 0.06, [0.005, 0.3, 0.3]);
    let wall = Obstacle::primitive(
        "wall",
        &PrimitiveShape::Box { half_extents: half },
        &Isometry3::translation(wx, c.y, c.z),
    )
    .unwrap();
    let q = Query {
        pose: Isometry3::identity(),
        obstacles: std::slice::from_ref(&wall),
        table: None,
        plane: None,
        avoid: Vec::new(),
        touch: Vec::new(),
        place: None,
        regrasp: None,
        hand: None,
        side: None,
        limit: usize::MAX,
        validated: false,
        explain: false,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        mass: m.properties.mass,
        center_of_mass: c,
        friction: 0.8,
        threshold: 1e-4,
    };
    let kept: std::collections::HashSet<usize> =
        answer(&q, &grasps, &[(hand.clone(), body)]).iter().map(|a| a.rank).collect();
    // Brute force: dense points of every link hull (vertices and many convex combinations) at
    // the grasp, at the start, at 40 steps of the approach and 20 of the closing; the distance
    // of the nearest to the wall box.
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let box_dist = |p: &nalgebra::Point3<f64>| {
        let d = [(p.x - wx).abs() - half[0], (p.y - c.y).abs() - half[1], (p.z - c.z).abs() - half[2]];
        let out = Vector3::new(d[0].max(0.0), d[1].max(0.0), d[2].max(0.0)).norm();
        out + d[0].max(d[1]).max(d[2]).min(0.0)
    };
    let mut removed = 0;
    for g in &grasps {
        let mut nearest = f64::INFINITY;
        let configs: Vec<(Isometry3<f64>, Vec<f64>)> = std::iter::once((g.palm_pose, g.dofs.clone()))
            .chain((0..=40).map(|k| {
                let t = f64::from(k) / 40.0;
                let tr = g.start_pose.translation.vector * (1.0 - t) + g.palm_pose.translation.vector * t;
                (Isometry3::from_parts(Translation3::from(tr), g.palm_pose.rotation), g.start_dofs.clone())
            }))
            // The fingers closing, the palm at the grasp.
            .chain((0..=20).map(|k| {
                let t = f64::from(k) / 20.0;
                let q = g.start_dofs.iter().zip(&g.dofs).map(|(a, b)| a + (b - a) * t).collect();
                (g.palm_pose, q)
            }))
            .collect();
        for (palm, q) in configs {
            let root = palm * hand.palm.inverse();
            let poses = link_poses(&hand, &q);
            for (l, link) in hand.links.iter().enumerate() {
                for hull in &link.convex {
                    if hull.is_empty() {
                        continue;
                    }
                    for k in 0..(hull.len() + 60) {
                        let p = if k < hull.len() {
                            hull[k]
                        } else {
                            let (a, b, w) = (
                                hull[(rnd() * hull.len() as f64) as usize % hull.len()],
                                hull[(rnd() * hull.len() as f64) as usize % hull.len()],
                                rnd(),
                            );
                            nalgebra::Point3::from(a.coords * w + b.coords * (1.0 - w))
                        };
                        nearest = nearest.min(box_dist(&(root * (poses[l] * p))));
                    }
                }
            }
        }
        let hit = nearest <= 1e-4;
        if !kept.contains(&g.rank) {
            removed += 1;
            // Removed: the brute force finds the hand at the wall, up to its sampling (3 mm).
            assert!(nearest < 3e-3, "rank {}: removed but {:.1} mm from the wall", g.rank, nearest * 1e3);
        } else {
            assert!(
                !hit,
                "rank {}: kept but a sampled point is {:.2} mm into the wall",
                g.rank,
                -nearest * 1e3
            );
        }
    }
    assert!(removed > 0 && removed < grasps.len(), "{removed} of {} removed", grasps.len());
    println!("wall: {removed} of {} grasps removed", grasps.len());
}

#[test]
fn the_committed_first_schema_file_opens_and_reads() {
    // tests/data/store_v1.db: schema version 1, written by `db add tests/data/cube_5cm.obj
    // --name cube --material wood` and `plan --db --object cube --candidates 64
    // --stable-planes`. Every later schema version must migrate it.
    let dir = temp("v1");
    let copy = dir.join("v1.db");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/store_v1.db"), &copy).unwrap();
    let mut store = Store::open(&copy).unwrap();
    assert_eq!(store.integrity_check().unwrap(), "ok");
    let o = store.object("cube").unwrap();
    assert_eq!((o.mesh.positions.len(), o.mesh.triangles.len()), (8, 12));
    assert_eq!(o.material.as_deref(), Some("wood"));
    // 5 cm cube of water density: 0.125 kg, centre of mass at its middle.
    assert!((o.mass - 0.125).abs() < 1e-12);
    assert!((o.properties.center_of_mass[2] - 0.025).abs() < 1e-12);
    assert_eq!(o.properties.stable_planes.len(), 6);
    let (run, grasps) = store.grasps("cube").unwrap().unwrap();
    assert_eq!(run.candidates, 64);
    assert_eq!(grasps.len(), 13);
    assert!(grasps.windows(2).all(|w| w[0].epsilon >= w[1].epsilon && w[1].rank == w[0].rank + 1));
    assert!(grasps.iter().all(|g| !g.contacts.is_empty() && g.dofs.len() == g.theta_ref.len()));
    let hand = store.load_hand(&grasps[0].hand_hash, &dir.join("hands")).unwrap();
    assert_eq!(hand.name, "sah_right");
    assert_eq!((hand.fingers.len(), hand.preshapes.len()), (4, 6), "the sidecar came back with the URDF");
    assert_eq!(o.superquadrics.as_ref().unwrap().parts.len(), 1);
    // Version 3 seeded the tasks with the project's three; they can be replaced and removed.
    let mut tasks = store.tasks().unwrap();
    let mut defaults = semgrasp_core::grasp::query::tasks::defaults();
    defaults.sort_by(|a, b| a.name.cmp(&b.name));
    assert_eq!(tasks, defaults);
    tasks[0].touch = vec!["body".into()];
    store.set_tasks(&tasks[..1]).unwrap();
    assert_eq!(store.tasks().unwrap()[0].touch, vec!["body".to_string()]);
    assert!(store.remove_task(&tasks[0].name).unwrap() && !store.remove_task("none").unwrap());
    assert_eq!(store.tasks().unwrap().len(), 2);
}

#[test]
fn hands_restore_from_the_database_alone_even_from_the_shared_data() {
    let dir = temp("hands");
    let db = dir.join("h.db");
    let mut store = Store::open(&db).unwrap();
    for name in ["sah_left", "svh_right", "franka_hand"] {
        let h = builtin::load(name, &Default::default()).unwrap();
        store.add_hand(&h).unwrap();
        let files = semgrasp_store::hands::hand_files(&h).unwrap();
        let parts: Vec<&[u8]> = files.iter().flat_map(|(p, b)| [p.as_bytes(), b.as_slice()]).collect();
        let back = store.load_hand(&semgrasp_store::codec::hash(&parts), &dir.join("restored")).unwrap();
        assert_eq!(back.name, h.name);
        assert_eq!(back.dofs.len(), h.dofs.len());
        assert_eq!(back.links.len(), h.links.len());
        // The restored model is the same hand: same link poses in a preshape.
        let q: Vec<f64> = h.preshapes.first().map_or(vec![0.0; h.dofs.len()], |p| p.dofs.clone());
        let (a, b) = (
            semgrasp_core::grasp::hand::kinematics::link_poses(&h, &q),
            semgrasp_core::grasp::hand::kinematics::link_poses(&back, &q),
        );
        assert!(
            a.iter().zip(&b).all(|(x, y)| (x.translation.vector - y.translation.vector).norm() < 1e-12),
            "{name}"
        );
        let verts = |h: &semgrasp_core::grasp::hand::Hand| {
            h.links.iter().map(|l| l.convex.iter().map(Vec::len).sum::<usize>()).sum::<usize>()
        };
        assert_eq!(verts(&back), verts(&h), "{name}: collision hulls");
    }
}

#[test]
fn a_detailed_hand_s_proxies_are_stored_with_it_and_read_back_from_the_database() {
    use semgrasp_core::grasp::sim::HandBody;
    let dir = temp("proxies");
    let db = dir.join("p.db");
    let mut store = Store::open(&db).unwrap();
    let h = builtin::load("shadow_right", &Default::default()).unwrap();
    store.add_hand(&h).unwrap();
    let hash = semgrasp_store::fingerprint::hand_hash(&h).unwrap();
    let built = HandBody::new(&h).unwrap();
    let replaced = |b: &HandBody| {
        b.proxy
            .as_ref()
            .map_or(0, |p| p.geoms.iter().zip(&b.geoms).filter(|(x, y)| x.points != y.points).count())
    };
    assert!(replaced(&built) > 0, "the Shadow Hand has detailed pieces");
    // Read back: the same proxies, bit for bit.
    let (_, back) = store.load_hand_body(&hash, &dir.join("a")).unwrap();
    assert_eq!(replaced(&back), replaced(&built));
    for (x, y) in back.proxy.as_ref().unwrap().geoms.iter().zip(&built.proxy.as_ref().unwrap().geoms) {
        assert_eq!(x.points, y.points);
    }
    // Read from the database, not rebuilt: a stored file that gives no piece a proxy leaves
    // every piece whole.
    let conn = rusqlite::Connection::open(&db).unwrap();
    let none = serde_json::to_string(&vec![serde_json::Value::Null; built.geoms.len()]).unwrap();
    let n = conn
        .execute(
            "UPDATE hand_files SET content = ?1 WHERE path LIKE '.semgrasp-proxies/%'",
            [none.as_bytes()],
        )
        .unwrap();
    assert_eq!(n, 1, "one stored proxies file");
    drop(conn);
    let (_, whole) = Store::open(&db).unwrap().load_hand_body(&hash, &dir.join("b")).unwrap();
    assert!(whole.proxy.is_none(), "the proxies were rebuilt instead of read");
    // The hand's hash is its description's alone, so adding it again finds it.
    assert_eq!(store.add_hand(&h).unwrap(), store.add_hand(&h).unwrap());
}

//! Every built-in hand loads with the structure its description declares, closes the right way,
//! and left and right hands mirror each other.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use nalgebra::{Point3, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::{link_poses, point_jacobian};
use semgrasp_core::grasp::hand::urdf::UrdfOptions;
use semgrasp_core::grasp::hand::{Hand, JointKind, Shape};

/// Links and joints counted straight from the URDF's XML.
fn urdf_counts(hand: &Hand) -> (usize, usize) {
    let text = std::fs::read_to_string(&hand.source).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    let n = |tag: &str| root.children().filter(|c| c.has_tag_name(tag)).count();
    (n("link"), n("joint"))
}

#[test]
fn every_builtin_hand_loads_with_its_declared_structure() {
    let names: Vec<String> = builtin::builtin().unwrap().into_iter().map(|(n, _)| n).collect();
    for want in [
        "barrett_bh8_280",
        "svh_right",
        "svh_left",
        "svh_dexurdf_right",
        "sdh",
        "allegro_right",
        "shadow_right",
        "franka_hand",
        "robotiq_2f85",
        "dlr_hand_ii",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} missing from {names:?}");
    }
    for name in &names {
        let hand = builtin::load(name, &UrdfOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        if hand.source.extension().and_then(|e| e.to_str()) == Some("urdf") {
            let (links, joints) = urdf_counts(&hand);
            assert_eq!((hand.links.len(), hand.joints.len()), (links, joints), "{name}");
        }
        // Every collision geometry has a convex hull with volume.
        for l in &hand.links {
            assert_eq!(l.convex.len(), l.collisions.len(), "{name}/{}", l.name);
        }
        assert!(hand.preshapes.len() >= 2, "{name}: preshapes");
        for p in &hand.preshapes {
            for (v, d) in p.dofs.iter().zip(&hand.dofs) {
                assert!(
                    *v >= d.lower - 1e-9 && *v <= d.upper + 1e-9,
                    "{name}/{}: {} out of range",
                    p.name,
                    d.name
                );
            }
        }
        assert!(hand.dofs.iter().all(|d| d.stiffness > 0.0), "{name}: stiffness");
        assert!(!hand.fingers.is_empty(), "{name}: fingers");
        // Every movable joint is driven by some DOF or held.
        for j in &hand.joints {
            if j.kind != JointKind::Fixed && j.coupling.terms.is_empty() {
                assert!(
                    name == "shadow_right" && j.name.starts_with("WR"),
                    "{name}: joint {} is not driven",
                    j.name
                );
            }
        }
    }
}

#[test]
fn actuated_dofs_are_those_the_sidecars_declare() {
    let dofs = |n: &str| builtin::load(n, &UrdfOptions { meshes: false }).unwrap().dofs.len();
    assert_eq!(dofs("svh_right"), 9);
    assert_eq!(dofs("svh_left"), 9);
    assert_eq!(dofs("svh_dexurdf_right"), 9);
    assert_eq!(dofs("barrett_bh8_280"), 4);
    assert_eq!(dofs("sdh"), 7);
    assert_eq!(dofs("allegro_right"), 16);
    assert_eq!(dofs("shadow_right"), 18);
    assert_eq!(dofs("franka_hand"), 1);
    assert_eq!(dofs("robotiq_2f85"), 1);
    assert_eq!(dofs("dlr_hand_ii"), 12);
    // The Barrett's couplings: fingers 1 and 2 spread oppositely, distal follows medial.
    let b = builtin::load("barrett_bh8_280", &UrdfOptions { meshes: false }).unwrap();
    let f1 = &b.joints[b.joint_index("finger_1_prox_joint").unwrap()].coupling;
    assert_eq!(f1.terms, vec![(b.dof_index("finger_2_prox_joint").unwrap(), -1.0)]);
    let d3 = &b.joints[b.joint_index("finger_3_dist_joint").unwrap()].coupling;
    assert_eq!(d3.terms, vec![(b.dof_index("finger_3_med_joint").unwrap(), 0.3217)]);
}

/// Closing a DOF in its declared direction moves its finger's links towards the grasp centre
/// (palm centre, 5 cm along the approach) or, for the thumb, towards the other fingertips.
#[test]
fn closing_velocities_close_the_hand() {
    for (name, _) in builtin::builtin().unwrap() {
        let hand = builtin::load(&name, &UrdfOptions { meshes: false }).unwrap();
        let q = hand
            .preshapes
            .iter()
            .find(|p| p.name == "open")
            .map_or_else(|| vec![0.0; hand.dofs.len()], |p| p.dofs.clone());
        let poses = link_poses(&hand, &q);
        let palm_c = hand.palm * Point3::from(Vector3::from(hand.palm_center));
        let approach = hand.palm.rotation * hand.approach;
        let centre = palm_c + approach * 0.05;
        for (k, d) in hand.dofs.iter().enumerate() {
            if d.closing_velocity == 0.0 {
                continue;
            }
            // The tip of every finger this DOF moves.
            let mut moved = 0;
            let mut rate = 0.0;
            for f in &hand.fingers {
                let p = poses[f.tip_link] * Point3::from(Vector3::from(f.tip));
                let jac = point_jacobian(&hand, &poses, f.tip_link, &p);
                let v = Vector3::new(jac[(0, k)], jac[(1, k)], jac[(2, k)]) * d.closing_velocity;
                if v.norm() < 1e-9 {
                    continue;
                }
                moved += 1;
                rate += v.dot(&(centre - p).normalize());
            }
            assert!(moved > 0, "{name}: closing DOF {} moves no fingertip", d.name);
            assert!(
                rate > 0.0,
                "{name}: closing DOF {} moves its fingertips away from the grasp centre {centre}",
                d.name
            );
        }
    }
}

#[test]
fn svh_left_and_right_are_mirror_images() {
    let right = builtin::load("svh_right", &UrdfOptions::default()).unwrap();
    let left = builtin::load("svh_left", &UrdfOptions::default()).unwrap();
    let mirror = |p: Point3<f64>| Point3::new(-p.x, p.y, p.z);
    for trial in 0..3 {
        let q: Vec<f64> = right
            .dofs
            .iter()
            .enumerate()
            .map(|(k, d)| d.lower + (d.upper - d.lower) * (((k * 7 + trial * 3) % 10) as f64 / 10.0))
            .collect();
        let ql: Vec<f64> = left
            .dofs
            .iter()
            .map(|d| q[right.dof_index(&d.name.replace("left_", "right_")).unwrap()])
            .collect();
        let (pr, pl) = (link_poses(&right, &q), link_poses(&left, &ql));
        for (i, l) in right.links.iter().enumerate() {
            let j = left.link_index(&l.name.replace("right_", "left_")).unwrap();
            let (a, b) = (mirror(pr[i] * Point3::origin()), pl[j] * Point3::origin());
            // The URDFs write angles to 3–4 decimals (1.571, 3.1416, and -1.5707 pitches near
            // gimbal lock): frames land up to ~80 µm off the exact mirror; 0.1 mm bounds it.
            assert!((a - b).norm() < 1e-4, "{}: {a} vs {b}", l.name);
            // Meshes: mirrored right vertices are the left ones, and both stay outward-wound.
            for (gr, gl) in l.collisions.iter().zip(&left.links[j].collisions) {
                let (Shape::Mesh { mesh: mr, .. }, Shape::Mesh { mesh: ml, .. }) = (&gr.shape, &gl.shape)
                else {
                    continue;
                };
                let world = |m: &semgrasp_core::semantics::Mesh, pose: nalgebra::Isometry3<f64>| {
                    let mut w = m.clone();
                    w.positions.iter_mut().for_each(|p| *p = pose * *p);
                    w
                };
                let (wr, wl) = (world(mr, pr[i] * gr.origin), world(ml, pl[j] * gl.origin));
                // Outwardness Σ area·(triangle centre − vertex centroid): 3 × volume for a closed
                // mesh, positive for any outward-wound one (several SVH meshes are open).
                let stats = |m: &semgrasp_core::semantics::Mesh| {
                    let c = m.positions.iter().fold(Vector3::zeros(), |a, p| a + p.coords)
                        / m.positions.len() as f64;
                    let out: f64 = (0..m.triangles.len())
                        .map(|t| {
                            let [a, b, cc] = m.triangle_points(t);
                            m.area_vector(t).dot(&((a.coords + b.coords + cc.coords) / 3.0 - c)) / 2.0
                        })
                        .sum();
                    (Point3::from(c), out)
                };
                let ((cr, or), (cl, ol)) = (stats(&wr), stats(&wl));
                assert!(or > 0.0 && ol > 0.0, "{}: inward-wound mesh ({or} / {ol})", l.name);
                assert!((or - ol).abs() < 1e-3 * or, "{}: {or} vs {ol}", l.name);
                // The URDFs write angles to 3–4 decimals (1.571, 3.1416, and -1.5707 pitches near gimbal
                // lock): up to ~80 µm off the exact mirror; 0.1 mm bounds it.
                assert!((mirror(cr) - cl).norm() < 1e-4, "{}: {} vs {cl}", l.name, mirror(cr));
            }
        }
    }
}

/// Jacobians with sidecar couplings folded in (the Barrett's −1 spread and 0.3217 distal
/// ratios, the SAH's 1:1 distal) agree with finite differences of FK.
#[test]
fn coupled_jacobians_match_finite_differences() {
    for name in ["barrett_bh8_280", "sah_right", "sah_left", "shadow_right"] {
        let hand = builtin::load(name, &UrdfOptions { meshes: false }).unwrap();
        let q: Vec<f64> = hand.dofs.iter().map(|d| 0.35 * d.lower + 0.65 * d.upper).collect();
        for f in &hand.fingers {
            common::assert_jacobian_matches_fd(&hand, &q, f.tip_link, Point3::new(0.004, 0.003, 0.01), true);
        }
    }
}

/// Links the description gives no inertial weigh their hulls (`docs/hands.md`, "Link masses"):
/// the Franka's URDF has none, and at 1000 kg/m³ its hand weighs what Franka's datasheet says
/// (0.73 kg, within 5 %); the Robotiq's URDF gives its base 0.227 kg and comments out its
/// fingers' CAD inertials (0.364 kg in all), which its hulls match within 5 %. A sidecar's
/// `mass` is the total, the base keeping its own; one below what the description gives is an
/// error naming the sidecar, as is a total for a hand with no link left without an inertial.
#[test]
fn links_without_inertials_weigh_their_hulls() {
    let total = |h: &Hand| h.links.iter().map(|l| l.mass).sum::<f64>();
    let franka = builtin::load("franka_hand", &UrdfOptions::default()).unwrap();
    assert!((total(&franka) / 0.73 - 1.0).abs() < 0.05, "Franka hand {:.3} kg", total(&franka));
    for f in ["panda_leftfinger", "panda_rightfinger"] {
        let l = &franka.links[franka.link_index(f).unwrap()];
        assert!(l.mass > 0.005 && l.mass < 0.05, "{f}: {} kg", l.mass);
    }
    let robotiq = builtin::load("robotiq_2f85", &UrdfOptions::default()).unwrap();
    assert!((total(&robotiq) / 0.363849 - 1.0).abs() < 0.05, "Robotiq {:.4} kg", total(&robotiq));
    let base = |h: &Hand| h.links[h.link_index("robotiq_arg2f_base_link").unwrap()].mass;
    assert_eq!(base(&robotiq), 0.22652);
    assert!(robotiq.links.iter().filter(|l| !l.convex.is_empty()).all(|l| l.mass > 0.001));
    let dir = std::env::temp_dir().join(format!("semgrasp-hands-mass-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(robotiq.sidecar.as_ref().unwrap()).unwrap();
    let with_mass = |name: &str, kg: f64| {
        let file = dir.join(name);
        std::fs::write(&file, text.replacen('{', &format!("{{\n  \"mass\": {kg},"), 1)).unwrap();
        builtin::load(file.to_str().unwrap(), &UrdfOptions::default())
    };
    let heavy = with_mass("heavy.json", 0.925).unwrap();
    assert!((total(&heavy) - 0.925).abs() < 1e-9 && base(&heavy) == 0.22652, "{}", total(&heavy));
    let e = with_mass("light.json", 0.1).unwrap_err().to_string();
    assert!(e.contains("light.json") && e.contains("mass") && e.contains("0.1"), "{e}");
    // A total for a hand whose every link has an inertial (the SAH) has nowhere to go: refused,
    // not ignored.
    let sah = builtin::load("sah_right", &UrdfOptions::default()).unwrap();
    assert!(sah.links.iter().filter(|l| !l.convex.is_empty()).all(|l| l.mass > 0.0));
    let sah_text = std::fs::read_to_string(sah.sidecar.as_ref().unwrap()).unwrap();
    let urdf = sah.sidecar.as_ref().unwrap().with_file_name("sah_right.urdf");
    let file = dir.join("sah_mass.json");
    let text = sah_text.replacen("\"sah_right.urdf\"", &format!("{:?}", urdf.to_str().unwrap()), 1).replacen(
        '{',
        "{\n  \"mass\": 2.0,",
        1,
    );
    std::fs::write(&file, text).unwrap();
    let e = builtin::load(file.to_str().unwrap(), &UrdfOptions::default()).unwrap_err().to_string();
    assert!(e.contains("sah_mass.json") && e.contains("mass") && e.contains("already has a mass"), "{e}");
}

//! The SAH model matches the dimension table in docs/hands.md, its left hand mirrors its
//! right, and its fingertip preshapes (and the SDH's and the Allegro's) close on a ball.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[path = "common/mesh_model.rs"]
mod mesh_model;
use mesh_model::model_from_mesh;
use nalgebra::Point3;
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::urdf::UrdfOptions;
use semgrasp_core::grasp::hand::{Hand, Shape};
use std::collections::HashMap;

/// `quantity -> numbers` from the SAH table of docs/hands.md.
fn table() -> HashMap<String, Vec<f64>> {
    let doc = include_str!("../docs/hands.md");
    let start = doc.find("| quantity | value | unit | source |").expect("SAH table");
    let mut out = HashMap::new();
    for line in doc[start..].lines().skip(2) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 5 {
            break;
        }
        let nums: Vec<f64> = cells[2]
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .filter(|s| !s.is_empty() && *s != "-" && *s != ".")
            .filter_map(|s| s.parse().ok())
            .collect();
        out.insert(cells[1].to_string(), nums);
    }
    out
}

fn joint_origin(h: &Hand, q: &[f64], joint: &str) -> Point3<f64> {
    let j = &h.joints[h.joint_index(joint).unwrap()];
    let poses = link_poses(h, q);
    (poses[j.parent] * j.origin) * Point3::origin()
}

#[test]
fn sah_matches_its_dimension_table() {
    let t = table();
    let h = builtin::load("sah_right", &UrdfOptions::default()).unwrap();
    assert_eq!(h.dofs.len(), 13);
    let deg = |k: &str| -> (f64, f64) { (t[k][0].to_radians(), t[k][1].to_radians()) };
    let range = |dof: &str| {
        let d = &h.dofs[h.dof_index(dof).unwrap()];
        (d.lower, d.upper)
    };
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
    for f in ["thumb", "index", "middle", "ring"] {
        assert!(close(range(&format!("{f}_abduction")), deg("abduction range")), "{f}");
        assert!(close(range(&format!("{f}_proximal")), deg("proximal flexion range")), "{f}");
        assert!(close(range(&format!("{f}_middle")), deg("middle flexion range")), "{f}");
        let distal = &h.joints[h.joint_index(&format!("{f}_distal")).unwrap()];
        assert_eq!(
            distal.coupling.terms,
            vec![(h.dof_index(&format!("{f}_middle")).unwrap(), t["distal coupling"][0])]
        );
        // Lengths: joint-to-joint distances at an arbitrary pose (they are rigid).
        let q: Vec<f64> = h.dofs.iter().map(|d| 0.5 * (d.lower + d.upper)).collect();
        let mm = |a: &str, b: &str| (joint_origin(&h, &q, a) - joint_origin(&h, &q, b)).norm() * 1e3;
        assert!(
            (mm(&format!("{f}_middle"), &format!("{f}_proximal")) - t["proximal length"][0]).abs() < 1e-6
        );
        assert!((mm(&format!("{f}_distal"), &format!("{f}_middle")) - t["middle length"][0]).abs() < 1e-6);
        assert!((mm(&format!("{f}_tip_joint"), &format!("{f}_distal")) - t["distal length"][0]).abs() < 1e-6);
        for (link, key) in
            [("proximal", "proximal width"), ("middle", "middle width"), ("distal", "distal width")]
        {
            let l = &h.links[h.link_index(&format!("{f}_{link}")).unwrap()];
            let Shape::Box { half_extents } = l.collisions[0].shape else { panic!("box") };
            assert!(
                (2.0 * half_extents.x * 1e3 - t[key][0]).abs() < 1e-9
                    && (2.0 * half_extents.y * 1e3 - t[key][0]).abs() < 1e-9
            );
        }
    }
    assert!(close(range("thumb_base"), deg("thumb base rotation range")));
    let q0 = vec![0.0; h.dofs.len()];
    let k = |f: &str| joint_origin(&h, &q0, &format!("{f}_abduction"));
    assert!((k("middle").z * 1e3 - t["knuckle height"][0]).abs() < 1e-9);
    assert!(((k("index").y - k("middle").y) * 1e3 - t["knuckle spacing"][0]).abs() < 1e-9);
    assert!(((k("middle").y - k("ring").y) * 1e3 - t["knuckle spacing"][0]).abs() < 1e-9);
    let tb = joint_origin(&h, &q0, "thumb_base") * 1e3;
    let want = &t["thumb base position"];
    assert!((tb.coords - nalgebra::Vector3::new(want[0], want[1], want[2])).norm() < 1e-9, "{tb}");
    // Splay: the index finger leans 6° away from the middle one at rest.
    let poses = link_poses(&h, &q0);
    let dir = |f: &str| {
        let tip = poses[h.link_index(&format!("{f}_tip")).unwrap()] * Point3::origin();
        (tip - k(f)).normalize()
    };
    let thumb = dir("thumb");
    assert!((thumb.z.asin().to_degrees() - t["thumb elevation"][0]).abs() < 1e-6, "{thumb}");
    let splay = dir("index").dot(&dir("middle")).acos().to_degrees();
    assert!((splay - t["finger splay"][0]).abs() < 1e-6, "{splay}");
    // Link masses: the table's density times each collision box's volume.
    for l in &h.links {
        if let Some(g) = l.collisions.first() {
            let Shape::Box { half_extents } = g.shape else { panic!("box") };
            let want = t["link density"][0] * 8.0 * half_extents.x * half_extents.y * half_extents.z;
            assert!((l.mass - want).abs() < 1e-12, "{}: {} vs {want}", l.name, l.mass);
        }
    }
    let palm = &h.links[h.root];
    let Shape::Box { half_extents } = palm.collisions[0].shape else { panic!("box") };
    let p = &t["palm box"];
    assert!((half_extents * 2e3 - nalgebra::Vector3::new(p[0], p[1], p[2])).norm() < 1e-9);
}

#[test]
fn sah_left_mirrors_sah_right() {
    let r = builtin::load("sah_right", &UrdfOptions::default()).unwrap();
    let l = builtin::load("sah_left", &UrdfOptions::default()).unwrap();
    assert_eq!((r.side.name(), l.side.name()), ("right", "left"));
    let m = |p: Point3<f64>| Point3::new(p.x, -p.y, p.z);
    for trial in 0..5 {
        let q: Vec<f64> = r
            .dofs
            .iter()
            .enumerate()
            .map(|(k, d)| d.lower + (d.upper - d.lower) * (((k * 5 + trial * 3) % 11) as f64 / 10.0))
            .collect();
        let (pr, pl) = (link_poses(&r, &q), link_poses(&l, &q));
        for (i, link) in r.links.iter().enumerate() {
            let j = l.link_index(&link.name).unwrap();
            for probe in [Point3::origin(), Point3::new(0.01, 0.02, 0.03)] {
                // A point and its mirror image: mirrored frames map mirrored local points.
                let a = m(pr[i] * probe);
                let b = pl[j] * m(probe);
                assert!((a - b).norm() < 1e-12, "{}: {a} vs {b}", link.name);
            }
            for (gr, gl) in link.visuals.iter().zip(&l.links[j].visuals) {
                let (Shape::Mesh { mesh: mr, .. }, Shape::Mesh { mesh: ml, .. }) = (&gr.shape, &gl.shape)
                else {
                    panic!("mesh")
                };
                let vr = semgrasp_core::semantics::mass::mass_properties(mr).unwrap();
                let vl = semgrasp_core::semantics::mass::mass_properties(ml).unwrap();
                assert!(vr.volume > 0.0 && vl.volume > 0.0, "{}: winding flipped back", link.name);
                assert!((vr.volume - vl.volume).abs() < 1e-15);
                for (a, b) in mr.positions.iter().zip(&ml.positions) {
                    assert!((m(pr[i] * gr.origin * a) - pl[j] * gl.origin * b).norm() < 1e-12);
                }
            }
        }
    }
}

/// A ball the size of a tennis ball (r = 3.3 cm) is the textbook precision grasp: the SAH's
/// `precision` and `tripod` preshapes, and the SDH's and the Allegro's `precision`, must reach
/// force closure on it. With the thumb base at 90° the SAH's reached it on at most 1 (precision)
/// and 8 (tripod) of 300 candidates on five shared YCB objects (precision none on the tennis
/// ball): the opposed thumb's tip stood 14 cm ahead of the palm, and the fingers closed behind
/// it.
#[test]
fn the_fingertip_preshapes_close_on_a_ball() {
    use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
    use semgrasp_core::grasp::superquadric::DecomposeOptions;
    use semgrasp_core::semantics::{LoadOptions, shapes};
    let ball = model_from_mesh(
        "ball",
        shapes::icosphere(0.033, 3),
        LoadOptions { mass: Some(0.058), ..Default::default() },
    );
    let object = PlanObject::new("ball", &ball, &DecomposeOptions::default()).unwrap();
    // The SDH's precision closed its fingers past its thumb (tips crossed, nothing between them),
    // and the Allegro's left its thumb unflexed: 0 of 120 on the tennis ball before each fix.
    // The Allegro's tripod stood its ring finger straight out of the palm (joint 9 at 1.5 rad,
    // the rest straight), where the object goes: 1 of 120 on the tennis ball; now the ring is
    // curled into the palm and the thumb, index and middle are precision's. The SDH's open
    // (every joint at 0) stood its fingers parallel 5.7 cm apart: 14 of 200 here.
    for (name, preshape) in [
        ("sah_right", "precision"),
        ("sah_right", "tripod"),
        ("sdh", "precision"),
        ("allegro_right", "precision"),
        ("allegro_right", "tripod"),
        ("sdh", "open"),
    ] {
        let hands = [PlanHand::new(builtin::load(name, &UrdfOptions::default()).unwrap()).unwrap()];
        let options = PlanOptions {
            candidates: 200,
            max_grasps: 20,
            preshapes: vec![preshape.into()],
            mass: Some(0.058),
            ..Default::default()
        };
        let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
        let r = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
        assert!(
            r.force_closure >= 40,
            "{name} {preshape}: force closure on {} of 200 candidates",
            r.force_closure
        );
        for g in &r.grasps {
            let fingers: std::collections::HashSet<_> =
                g.contacts.iter().filter_map(|c| hands[0].body.link_finger[c.link]).collect();
            assert!(fingers.len() >= 2, "{name} {preshape}: a grasp on fingers {fingers:?}");
        }
    }
}

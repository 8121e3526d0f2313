//! Collision proxies of detailed hand meshes, against parry's exact queries and against the
//! simulation on the full pieces: every proxy contains its piece and lies within 0.5 mm of it,
//! and grasps simulated with proxies end where the full pieces end (the second stage finishes
//! on the pieces themselves), without penetration.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::sim::{penetration, ycb};
use parry3d_f64::math::Pose;
use parry3d_f64::query::PointQuery;
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::candidates::{generate, hand_runs};
use semgrasp_core::grasp::planner::{PlanHand, PlanObject, PlanOptions, Problem};
use semgrasp_core::grasp::sim::proxy::TOLERANCE;
use semgrasp_core::grasp::sim::{HandBody, ObjectShape, Scene, SimOptions, convert, simulate};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

#[test]
fn proxies_contain_their_pieces_within_half_a_millimetre() {
    for name in ["allegro_right", "shadow_right"] {
        let hand = builtin::load(name, &Default::default()).unwrap();
        let body = HandBody::new(&hand).unwrap();
        let proxy = body.proxy.as_deref().unwrap_or_else(|| panic!("{name} has detailed pieces"));
        let mut replaced = 0;
        for (full, p) in body.geoms.iter().zip(&proxy.geoms) {
            if full.points.len() == p.points.len() {
                continue;
            }
            replaced += 1;
            assert!(3 * p.points.len() <= full.points.len());
            for v in &full.points {
                assert!(
                    p.shape.contains_point(&Pose::IDENTITY, convert::point(v)) || {
                        p.shape.distance_to_point(&Pose::IDENTITY, convert::point(v), true) < 1e-12
                    }
                );
            }
            for v in &p.points {
                let d = full.shape.distance_to_point(&Pose::IDENTITY, convert::point(v), true);
                assert!(d <= TOLERANCE + 1e-12, "{name}: a proxy vertex {d} m outside its piece");
            }
        }
        assert!(replaced > 0, "{name}");
    }
}

#[test]
fn grasps_with_proxies_end_where_the_full_pieces_end() {
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let model =
        ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    let object = PlanObject::new("can", &model, &DecomposeOptions::default()).unwrap();
    let hands = [PlanHand::new(builtin::load("allegro_right", &Default::default()).unwrap()).unwrap()];
    let options = PlanOptions { candidates: 40, seed: 5, ..Default::default() };
    let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
    let cands = generate(&problem, hand_runs(&problem)[0], 0, 1.0).unwrap();
    let (hand, body) = (&hands[0].hand, &hands[0].body);
    assert!(body.proxy.is_some());
    let mut full = (**body).clone();
    full.proxy = None;
    let scene = Scene::new(ObjectShape::new(&ycb("ycb_005_tomato_soup_can")).unwrap());
    let opts = SimOptions::default();
    let (mut same, mut total) = (0, 0);
    for c in &cands {
        let a = simulate(hand, body, &scene, &c.start, &opts).unwrap();
        let b = simulate(hand, &full, &scene, &c.start, &opts).unwrap();
        assert!(penetration(body, &scene.object, &a.link_poses) < 1e-9, "candidate {} penetrates", c.id);
        assert!(a.contacts.iter().all(|k| k.distance < opts.threshold));
        total += 1;
        let close = a.failure == b.failure && a.dofs.iter().zip(&b.dofs).all(|(x, y)| (x - y).abs() < 1e-2);
        same += usize::from(close);
    }
    assert!(same * 10 >= total * 9, "{same} of {total} end as with the full pieces");
}

/// Building a detailed hand's proxies is most of preparing it (Shadow: 1.26 of 1.46 G
/// instructions of `PlanHand::new`), so they are cached on disk under a hash of the hand's
/// pieces. The cached proxies are bit for bit the built ones, a second build reads the file (a
/// file saying a piece has no proxy is obeyed), and a corrupt file is rebuilt and rewritten.
#[test]
fn proxies_are_cached_bit_for_bit_and_a_corrupt_cache_is_rebuilt() {
    use semgrasp_core::grasp::sim::proxy_cache;
    let hand = builtin::load("allegro_right", &Default::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("semgrasp-proxy-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let points = |b: &HandBody| -> Vec<Vec<[u64; 3]>> {
        let proxy = b.proxy.as_deref().unwrap();
        proxy
            .geoms
            .iter()
            .map(|g| g.points.iter().map(|p| [p.x, p.y, p.z].map(f64::to_bits)).collect())
            .collect()
    };
    let built = HandBody::with_proxy_cache(&hand, None).unwrap();
    let first = HandBody::with_proxy_cache(&hand, Some(&dir)).unwrap();
    let pieces: Vec<&[nalgebra::Point3<f64>]> = built.geoms.iter().map(|g| g.points.as_slice()).collect();
    let file = proxy_cache::file(&pieces, &dir);
    assert!(file.is_file(), "{} written", file.display());
    let second = HandBody::with_proxy_cache(&hand, Some(&dir)).unwrap();
    assert_eq!(points(&first), points(&built));
    assert_eq!(points(&second), points(&built));

    // The file is what the second build used: one that gives the first detailed piece no proxy
    // leaves that piece whole.
    let text = std::fs::read_to_string(&file).unwrap();
    let mut raw: Vec<Option<Vec<[f64; 3]>>> = serde_json::from_str(&text).unwrap();
    let k = raw.iter().position(Option::is_some).unwrap();
    raw[k] = None;
    std::fs::write(&file, serde_json::to_string(&raw).unwrap()).unwrap();
    let obeyed = HandBody::with_proxy_cache(&hand, Some(&dir)).unwrap();
    assert_eq!(obeyed.proxy.as_deref().unwrap().geoms[k].points, built.geoms[k].points);

    // Corrupt: rebuilt, and the file rewritten with the built proxies.
    std::fs::write(&file, "{ not json").unwrap();
    let rebuilt = HandBody::with_proxy_cache(&hand, Some(&dir)).unwrap();
    assert_eq!(points(&rebuilt), points(&built));
    let again: Vec<Option<Vec<[f64; 3]>>> =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(again.iter().filter(|r| r.is_some()).count(), raw.iter().filter(|r| r.is_some()).count() + 1);
    let _ = std::fs::remove_dir_all(&dir);
}

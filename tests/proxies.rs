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

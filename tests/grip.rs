//! The grip of planned grasps on YCB objects at their real masses (the shared data's MANIFEST):
//! torque limits honoured, the reasons reported, the torques and references consistent with the
//! contact forces, and the disturbance ranking.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::Vector3;
use semgrasp_core::grasp::analysis::torques::{LinkForce, joint_torques};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{
    CancelToken, Dedup, PlanHand, PlanObject, PlanOptions, PlanResult, Problem, Rank, plan,
};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

/// YCB masses from the shared data's MANIFEST (kg).
const MUSTARD_KG: f64 = 0.603;
const BLEACH_KG: f64 = 1.131;

fn run(name: &str, mass: f64, rank: Rank) -> (PlanHand, PlanResult) {
    run_keeping(name, mass, rank, 20, PlanOptions::default().chunk)
}

fn run_keeping(name: &str, mass: f64, rank: Rank, max_grasps: usize, chunk: usize) -> (PlanHand, PlanResult) {
    run_with(name, mass, PlanOptions { max_grasps, chunk, rank, ..Default::default() })
}

/// 300 candidates of the SAH right on `name` at `mass`, seed 3, the rest of `options` as given.
fn run_with(name: &str, mass: f64, options: PlanOptions) -> (PlanHand, PlanResult) {
    let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
    let load = LoadOptions { decode_texture: false, mass: Some(mass), ..Default::default() };
    let m = ObjectModel::load(&path, &load).unwrap();
    let o = PlanObject::new(name, &m, &DecomposeOptions::default()).unwrap();
    let hand = PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap();
    let options = PlanOptions { candidates: 300, seed: 3, mass: Some(mass), ..options };
    let hands = std::slice::from_ref(&hand);
    let r =
        plan(&Problem { object: &o, hands, annotations: &[], options }, &CancelToken::new(), |_| {}).unwrap();
    (hand, r)
}

#[test]
fn kept_grasps_stay_within_the_torque_limits_and_their_torques_are_the_forces_jacobians() {
    let (hand, r) = run("ycb_021_bleach_cleanser", BLEACH_KG, Rank::Epsilon);
    assert!(!r.grasps.is_empty());
    // The SAH's URDF gives 2 N·m per DOF; the grip keeps 20 % in reserve.
    let limit = 0.8 * 2.0;
    assert!(r.stats.rejections.get("torque_limit").copied().unwrap_or(0) > 0, "{:?}", r.stats.rejections);
    let h = &hand.hand;
    for g in &r.grasps {
        for (k, t) in g.torques.iter().enumerate() {
            assert!(t.abs() <= limit + 1e-6, "DOF {} at {t} N·m", h.dofs[k].name);
        }
        // θ_ref = θ + K⁻¹τ.
        for ((t, q), (r, d)) in g.torques.iter().zip(&g.dofs).zip(g.theta_ref.iter().zip(&h.dofs)) {
            assert!((r - (q + t / d.stiffness)).abs() < 1e-12);
        }
        // The forces balance the weight.
        let total: Vector3<f64> = g.forces.iter().map(|f| Vector3::from(*f)).sum();
        assert!(
            (total - Vector3::new(0.0, 0.0, BLEACH_KG * 9.81)).norm() < 1e-3 * BLEACH_KG * 9.81,
            "{total}"
        );
        // τ − Σ Jᵀf − g(θ) is only what the fingers' own deflection takes (the contacts are
        // 10 µm/N springs in series with the joints): within a tenth of the largest torque.
        let root = g.palm_pose * h.palm.inverse();
        let inv = root.inverse();
        let lf: Vec<LinkForce> = g
            .contacts
            .iter()
            .zip(&g.forces)
            .map(|(c, f)| LinkForce {
                link: c.link,
                point: inv * c.point,
                force: inv.rotation * Vector3::from(*f),
            })
            .collect();
        let recomputed =
            joint_torques(h, &g.dofs, &lf, Some(&(inv.rotation * Vector3::new(0.0, 0.0, -9.81))));
        let worst = g.torques.iter().zip(&recomputed).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let largest = g.torques.iter().map(|t| t.abs()).fold(0.0, f64::max);
        assert!(worst < 0.1 * largest + 1e-3, "torques {:?} vs Σ Jᵀf + g {:?}", g.torques, recomputed);
    }
}

#[test]
fn rank_by_disturbance_orders_the_kept_grasps_by_the_force_they_resist() {
    let (_, r) = run("ycb_006_mustard_bottle", MUSTARD_KG, Rank::Disturbance);
    let d: Vec<f64> = r.grasps.iter().map(|g| g.resisted_force).collect();
    assert!(d.len() >= 2);
    assert!(d.windows(2).all(|w| w[0] >= w[1]), "{d:?}");
    for g in &r.grasps {
        assert!((0.0..=1.0).contains(&g.planned_disturbance));
        assert!(g.resisted_force >= 0.0 && g.resisted_torque >= 0.0);
    }
    // A grasp planned for all of the disturbance resists it (the set's relaxation is
    // conservative, the resisted force exact along 256 directions).
    let weight = MUSTARD_KG * 9.81;
    for g in r.grasps.iter().filter(|g| g.planned_disturbance > 0.999) {
        assert!(
            g.resisted_force >= 0.98 * weight,
            "planned 1 but resists {} N of {weight} N",
            g.resisted_force
        );
    }
}

/// Grips are solved only for the grasps that rank into the kept set (`planner::kept`), and the
/// set is still the one of gripping every force closure first: a grasp whose grip is refused
/// gives its place to the next. On the bleach bottle at its real mass the best-ranked force
/// closures include grasps the SAH's torque limits refuse; keeping 10 must give the first 10
/// of keeping every grasp (where every non-duplicate force closure is gripped), while solving
/// fewer grips. All candidates in one chunk: the set is chosen once, so a refused grip must be
/// refilled within that choice.
#[test]
fn grasps_gripped_only_when_they_rank_in_keep_the_set_of_gripping_all() {
    let (_, few) = run_keeping("ycb_021_bleach_cleanser", BLEACH_KG, Rank::Epsilon, 10, 1000);
    let (_, all) = run_keeping("ycb_021_bleach_cleanser", BLEACH_KG, Rank::Epsilon, 100_000, 1000);
    let ids = |r: &PlanResult| r.grasps.iter().map(|g| g.id).collect::<Vec<_>>();
    assert_eq!(few.grasps.len(), 10);
    assert_eq!(ids(&few), ids(&all)[..10].to_vec());
    for (a, b) in few.grasps.iter().zip(&all.grasps) {
        assert_eq!(a.theta_ref, b.theta_ref);
    }
    let refused = |r: &PlanResult| r.stats.rejections.get("torque_limit").copied().unwrap_or(0);
    assert!(refused(&few) > 0, "a refused grip among the best ranked: {:?}", few.stats.rejections);
    assert!(refused(&few) < refused(&all), "{} vs {} refused", refused(&few), refused(&all));
    // Every candidate is counted once: accepted (gripped or not) or rejected.
    let rejected: usize = few.stats.rejections.values().sum();
    assert_eq!(rejected + few.force_closure, few.candidates);
}

/// A grasp whose grip is planned for less than `min_planned` of the disturbance set is dropped
/// (`disturbance_below_minimum`), and no other: with every accepted grasp kept (no cap, no
/// near-duplicates), the kept set is exactly the one planned with no minimum, less the grasps
/// planned below it, in the same order and with the same grips.
#[test]
fn grasps_planned_for_less_than_the_minimum_fraction_are_dropped_and_no_others() {
    const MIN: f64 = 0.1;
    let keep_all = |min_planned| PlanOptions {
        min_planned,
        max_grasps: 100_000,
        dedup: Dedup { position: -1.0, angle: -1.0, dofs: -1.0 },
        ..Default::default()
    };
    let (_, all) = run_with("ycb_006_mustard_bottle", MUSTARD_KG, keep_all(0.0));
    let (_, some) = run_with("ycb_006_mustard_bottle", MUSTARD_KG, keep_all(MIN));
    let expected: Vec<_> = all.grasps.iter().filter(|g| g.planned_disturbance >= MIN).collect();
    let below = all.grasps.len() - expected.len();
    assert!(below > 0 && !expected.is_empty(), "{below} of {} below {MIN}", all.grasps.len());
    let kept: Vec<u64> = some.grasps.iter().map(|g| g.id).collect();
    assert_eq!(kept, expected.iter().map(|g| g.id).collect::<Vec<_>>());
    for (a, b) in some.grasps.iter().zip(&expected) {
        assert_eq!(a.theta_ref, b.theta_ref);
    }
    assert_eq!(some.stats.rejections.get("disturbance_below_minimum").copied(), Some(below));
    assert_eq!(all.stats.rejections.get("disturbance_below_minimum"), None);
}

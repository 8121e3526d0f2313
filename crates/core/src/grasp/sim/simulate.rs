//! The grasp algorithm: back off if the start collides, approach until the first contact,
//! close each finger group ([`super::phases`]), lift off the scene's table and close again
//! while a finger meets it (and the caller asks for it), collect contacts.
//!
//! In: a hand and its [`HandBody`], a [`Scene`], a [`GraspStart`] (palm pose in the object
//! frame, DOF values, approach direction) and [`SimOptions`]. Out: [`SimulatedGrasp`].
//! Closing follows `docs/conventions.md`: a contact on a link stops every DOF that moves that
//! link; DOFs that move only links further out keep closing; a link touching an obstacle or
//! another finger stops too and the contact is recorded as such.

use super::body::HandBody;
use super::contacts::object_contacts;
pub use super::grasp::{Failure, GraspStart, ObstacleContact, SimStats, SimulatedGrasp};
use super::phases::Candidate;
use super::scene::Scene;
use super::{SimError, SimOptions};
use crate::grasp::hand::Hand;
use crate::grasp::hand::kinematics::link_poses;
use nalgebra::{Isometry3, Vector3};
use std::time::Instant;

fn check(hand: &Hand, start: &GraspStart) -> Result<Vector3<f64>, SimError> {
    if start.dofs.len() != hand.dofs.len() {
        return Err(SimError::Input(format!(
            "hand {} has {} DOFs but the start gives {} values",
            hand.name,
            hand.dofs.len(),
            start.dofs.len()
        )));
    }
    let pose = start.palm_pose.to_homogeneous();
    if start.dofs.iter().chain(pose.iter()).any(|v| !v.is_finite()) {
        return Err(SimError::Input("the start pose or DOF values are not finite".into()));
    }
    let u = start.approach.unwrap_or(start.palm_pose.rotation * hand.approach);
    u.try_normalize(1e-12)
        .filter(|u| u.iter().all(|v| v.is_finite()))
        .ok_or_else(|| SimError::Input("the approach direction has no length".into()))
}

/// Simulates one grasp candidate: back off if the start collides, approach to the first
/// touch, close every finger by conservative advancement, collect the contacts.
///
/// ```no_run
/// use nalgebra::{Isometry3, Vector3};
/// use semgrasp_core::grasp::hand::builtin;
/// use semgrasp_core::grasp::sim::{GraspStart, HandBody, ObjectShape, Scene, SimOptions, simulate};
/// use semgrasp_core::semantics::default_object::default_model;
///
/// let hand = builtin::load("sah_right", &Default::default())?;
/// let body = HandBody::new(&hand)?;
/// let scene = Scene::new(ObjectShape::new(&default_model(&Default::default())?.mesh)?);
/// let start = GraspStart {
///     palm_pose: Isometry3::translation(-0.2, 0.0, 0.05),
///     dofs: hand.preshape("power").map(|p| p.dofs.clone()).unwrap_or_default(),
///     approach: Some(Vector3::x()),
///     spin: None,
///     depth: None,
/// };
/// let grasp = simulate(&hand, &body, &scene, &start, &SimOptions::default())?;
/// println!("{} contacts, failure {:?}", grasp.contacts.len(), grasp.failure);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    hand: &Hand,
    body: &HandBody,
    scene: &Scene,
    start: &GraspStart,
    opts: &SimOptions,
) -> Result<SimulatedGrasp, SimError> {
    simulate_lifting(hand, body, scene, start, opts, &mut |_| true)
}

/// [`simulate`], asking `lift` before each lift off the scene's table whether to lift: it sees
/// the grasp as the closing left it, a finger on the table (`docs/conventions.md`, "Closing").
/// Where it says no (or no lift is free, or the budget is spent), that grasp is the result.
pub fn simulate_lifting(
    hand: &Hand,
    body: &HandBody,
    scene: &Scene,
    start: &GraspStart,
    opts: &SimOptions,
    lift: &mut dyn FnMut(&SimulatedGrasp) -> bool,
) -> Result<SimulatedGrasp, SimError> {
    let t0 = Instant::now();
    let u = check(hand, start)?;
    let mut c = Candidate::new((hand, body, scene, opts), &start.palm_pose, &start.dofs, u);
    let mut failure = c.back_off().and_then(|extra| c.approach(extra, start.spin, start.depth)).err();
    while failure.is_none() {
        if let Err(f) = c.close() {
            failure = Some(f);
            break;
        }
        let Some(up) = c.may_lift() else { break };
        let now = grasp_of(&mut c, None, t0);
        if !lift(&now) || !c.lift(&up) {
            return Ok(now);
        }
    }
    Ok(grasp_of(&mut c, failure, t0))
}

/// The grasp the candidate is in now: its links placed, its contacts on the object collected.
fn grasp_of(c: &mut Candidate, failure: Option<Failure>, t0: Instant) -> SimulatedGrasp {
    let (hand, body, scene, opts) = (c.hand, c.body, c.scene, c.opts);
    let link_poses: Vec<Isometry3<f64>> = link_poses(hand, &c.q).into_iter().map(|p| c.root * p).collect();
    let mut queries = 0;
    // A rejected start never reached the object: its pose may be deep inside, where contacts
    // would mean nothing (and cost every nearby triangle).
    let contacts = if matches!(failure, Some(Failure::StartsInCollision { .. })) {
        Vec::new()
    } else {
        let adv = &c.adv;
        object_contacts(
            body,
            &scene.object,
            &link_poses,
            opts.threshold,
            &|g, k| adv.cover_hint(g, k),
            &mut queries,
        )
    };
    c.stats.distance_queries += queries;
    let mut stats = c.stats.clone();
    stats.elapsed = t0.elapsed();
    SimulatedGrasp {
        palm_pose: c.root * hand.palm,
        dofs: c.q.clone(),
        link_poses,
        contacts,
        obstacle_contacts: c.obstacle_contacts.clone(),
        finger_contacts: c.finger_contacts.clone(),
        failure,
        stats,
    }
}

/// The default start of `semgrasp simulate`: the hand's approach turned onto +x, its palm
/// centre 5 cm outside the object's bounding sphere on the line through the sphere's centre.
pub fn default_palm_pose(hand: &Hand, object: &super::ObjectShape) -> Isometry3<f64> {
    use nalgebra::{Translation3, UnitQuaternion};
    let rot = UnitQuaternion::rotation_between(&hand.approach, &Vector3::x())
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    let s = object.sphere;
    let at = s.center - Vector3::x() * (s.radius + 0.05) - rot * Vector3::from(hand.palm_center);
    Isometry3::from_parts(Translation3::from(at.coords), rot)
}

/// The default preshape of `semgrasp simulate`: `power` if the hand has one, else its first,
/// else all zeros.
pub fn default_dofs(hand: &Hand) -> Vec<f64> {
    hand.preshape("power").or(hand.preshapes.first()).map_or(vec![0.0; hand.dofs.len()], |p| p.dofs.clone())
}

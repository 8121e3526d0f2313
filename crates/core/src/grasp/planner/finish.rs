//! What a kept grasp carries beyond its quality: the wrench-hull volume, the impedance
//! references of its grip's torques, and the stable planes it is feasible on.
//!
//! In: the candidate, its accepted evaluation and grip, the problem, the table scenes of its
//! hand run.
//! Out: a [`PlannedGrasp`] (bimanual partners are filled in at the end of the run).

use super::candidates::Candidate;
use super::evaluate::Accepted;
use super::{PlannedContact, PlannedGrasp, Problem, tables};
use crate::grasp::analysis::grip::Grip;
use crate::grasp::analysis::torques::impedance_reference;
use crate::grasp::analysis::{Contact, ContactModel, WrenchSpace, hull_volume};
use crate::grasp::sim::Scene;
use nalgebra::Translation3;

/// Cone edges of the volume measure: a full 6D hull grows fast with its points, so the volume
/// uses 4-edge cones on at most [`VOLUME_CONTACTS`] contacts.
pub const VOLUME_EDGES: usize = 4;
/// Contacts in the volume measure at most (spread by farthest-point selection).
pub const VOLUME_CONTACTS: usize = 12;

/// Up to [`VOLUME_CONTACTS`] contacts, spread: the first, then repeatedly the one farthest
/// (in position, plus normal difference scaled by 1 cm) from those chosen.
fn spread(c: &[Contact]) -> Vec<Contact> {
    if c.len() <= VOLUME_CONTACTS {
        return c.to_vec();
    }
    let d = |a: &Contact, b: &Contact| {
        (a.point - b.point).norm() + 0.01 * (a.normal.into_inner() - b.normal.into_inner()).norm()
    };
    let mut chosen = vec![0];
    while chosen.len() < VOLUME_CONTACTS {
        let next = (0..c.len())
            .filter(|i| !chosen.contains(i))
            .max_by(|&a, &b| {
                let da = chosen.iter().map(|&k| d(&c[a], &c[k])).fold(f64::INFINITY, f64::min);
                let db = chosen.iter().map(|&k| d(&c[b], &c[k])).fold(f64::INFINITY, f64::min);
                da.total_cmp(&db).then(b.cmp(&a))
            })
            .unwrap_or(0);
        chosen.push(next);
    }
    chosen.into_iter().map(|i| c[i]).collect()
}

/// Completes a kept grasp with its grip. `tables[k]` is the scene with stable plane k's table,
/// if planned.
pub fn finish(
    problem: &Problem,
    cand: &Candidate,
    acc: &Accepted,
    grip: &Grip,
    friction: f64,
    tables: &[Scene],
) -> PlannedGrasp {
    let opts = &problem.options;
    let h = &problem.hands[cand.run.hand];
    let hand = &h.hand;
    let obj = problem.object;
    let space = WrenchSpace {
        center_of_mass: obj.center_of_mass,
        torque_radius: obj.torque_radius,
        friction,
        cone_edges: opts.cone_edges,
        model: ContactModel::Point,
        torsional_friction: 0.0,
    };
    let volume =
        hull_volume(&WrenchSpace { cone_edges: VOLUME_EDGES, ..space }.wrenches(&spread(&acc.contacts)))
            .unwrap_or(0.0);
    let theta_ref = impedance_reference(hand, &acc.sim.dofs, &grip.torques);
    // A grasp planned for a resting pose was simulated with its table: feasible there.
    let rest = cand.run.rest.map(|r| &obj.rests[r]);
    let stable_planes: Vec<usize> = tables
        .iter()
        .enumerate()
        .filter(|(k, scene)| {
            rest.is_some_and(|r| r.plane == *k)
                || tables::feasible(
                    hand,
                    &h.body,
                    &cand.start,
                    &acc.sim,
                    &obj.stable_planes[*k],
                    scene,
                    &opts.sim,
                )
        })
        .map(|(k, _)| k)
        .collect();
    let regrasp_pairs = stable_planes
        .iter()
        .enumerate()
        .flat_map(|(i, &a)| stable_planes[i + 1..].iter().map(move |&b| [a, b]))
        .collect();
    let approach = cand.start.approach.unwrap_or(cand.start.palm_pose.rotation * hand.approach).normalize();
    let behind = acc.sim.stats.began_behind;
    PlannedGrasp {
        id: cand.id,
        hand: cand.run.hand,
        side: hand.side,
        half: cand.run.half,
        rest: rest.map(|r| (r.plane, r.roll)),
        preshape: hand.preshapes[cand.preshape].name.clone(),
        palm_pose: acc.sim.palm_pose,
        start_pose: Translation3::from(-approach * behind) * cand.start.palm_pose,
        start_dofs: cand.start.dofs.clone(),
        approach,
        dofs: acc.sim.dofs.clone(),
        contacts: acc
            .sim
            .contacts
            .iter()
            .map(|c| PlannedContact { point: c.point, normal: c.normal.into_inner(), link: c.link })
            .collect(),
        epsilon: acc.epsilon,
        epsilon_upper: acc.epsilon_upper,
        volume,
        gravity: super::runs::run_gravity(problem, cand.run),
        forces: grip.forces.clone(),
        resisted_force: grip.resisted_force,
        resisted_torque: grip.resisted_torque,
        planned_disturbance: grip.planned,
        torques: grip.torques.clone(),
        theta_ref,
        stable_planes,
        regrasp_pairs,
        bimanual_pairs: Vec::new(),
        plane_grips: Vec::new(),
    }
}

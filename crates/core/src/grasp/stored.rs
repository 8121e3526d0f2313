//! The grasp record a robot reads back: what the database stores of a planned grasp, and the
//! way back to the planner's [`PlannedGrasp`] (what the app shows when it reopens an object).
//!
//! In: a [`StoredGrasp`] (decoded by the store) and the hand it names. Out: a [`PlannedGrasp`],
//! or the record answered by the robot's [`query`](super::query).

use crate::grasp::hand::{Hand, Side};
use crate::grasp::planner::plane_grips::PlaneGrip;
use crate::grasp::planner::{Half, PlannedContact, PlannedGrasp};
use nalgebra::{Isometry3, Point3, Vector3};

/// A contact as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredContact {
    /// Object frame.
    pub point: Point3<f64>,
    /// Into the object.
    pub normal: Vector3<f64>,
    /// Link name.
    pub link: String,
}

/// A grasp's physics check as stored (`docs/validation.md`).
#[derive(Debug, Clone, PartialEq)]
pub struct StoredValidation {
    /// Whether the hold test passed.
    pub hold: bool,
    /// Whether the push test passed.
    pub push: bool,
    /// The whole verdict (the `validate` JSON of this grasp).
    pub json: serde_json::Value,
}

impl StoredValidation {
    /// Reads a stored verdict: `{"hold": {"passed": …}, "push": {"passed": …}, …}`.
    pub fn from_json(json: serde_json::Value) -> Option<StoredValidation> {
        let passed = |k: &str| json.get(k)?.get("passed")?.as_bool();
        Some(StoredValidation { hold: passed("hold")?, push: passed("push")?, json })
    }
    /// Passed both tests.
    pub fn passed(&self) -> bool {
        self.hold && self.push
    }
}

/// A grasp as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredGrasp {
    /// 0 = best.
    pub rank: usize,
    /// Hand name.
    pub hand: String,
    /// Hand content hash.
    pub hand_hash: String,
    /// The hand's side.
    pub side: Side,
    /// The bimanual half it holds, if it is one of a bimanual set.
    pub half: Option<Half>,
    /// Preshape.
    pub preshape: String,
    /// Palm at the grasp.
    pub palm_pose: Isometry3<f64>,
    /// Palm where the approach began.
    pub start_pose: Isometry3<f64>,
    /// Preshape DOFs.
    pub start_dofs: Vec<f64>,
    /// Approach direction.
    pub approach: Vector3<f64>,
    /// DOFs at contact.
    pub dofs: Vec<f64>,
    /// Impedance reference.
    pub theta_ref: Vec<f64>,
    /// Joint torques.
    pub torques: Vec<f64>,
    /// Contact forces (N).
    pub forces: Vec<[f64; 3]>,
    /// Contacts.
    pub contacts: Vec<StoredContact>,
    /// Epsilon.
    pub epsilon: f64,
    /// Its upper bound.
    pub epsilon_upper: f64,
    /// Wrench-hull volume.
    pub volume: f64,
    /// The disturbance force (N) resisted in every direction under θ_ref (0 for grasps
    /// stored before it was computed).
    pub resisted_force: f64,
    /// The disturbance torque (N·m) resisted in every direction.
    pub resisted_torque: f64,
    /// The fraction of the planned disturbance the forces were planned for.
    pub planned_disturbance: f64,
    /// The resting pose it was planned for: stable plane and roll (rad).
    pub rest: Option<(usize, f64)>,
    /// The physics check, once `semgrasp validate --db` has run on it.
    pub validation: Option<StoredValidation>,
    /// Feasible stable planes.
    pub stable_planes: Vec<usize>,
    /// Regrasp pairs.
    pub regrasp_pairs: Vec<[usize; 2]>,
    /// Its grip per feasible stable plane, solved at plan time.
    pub plane_grips: Vec<PlaneGrip>,
}

impl StoredGrasp {
    /// The gravity (object frame) its grip holds against, for a run planned under `run_gravity`:
    /// a grasp planned for a resting pose holds against its own plane's grip's gravity (the
    /// pose's), any other the run's.
    pub fn gravity(&self, run_gravity: &Vector3<f64>) -> Vector3<f64> {
        self.rest
            .and_then(|(k, _)| self.plane_grips.iter().find(|p| p.plane == k))
            .map_or(*run_gravity, |p| Vector3::from(p.gravity))
    }

    /// The planner's grasp this row was written from, for `hand` (at index `hand_index` of the
    /// caller's hand list; it must be the hand the row names), planned in a run under
    /// `run_gravity`. None when a contact names a link the hand does not have. Bimanual
    /// partners are not stored: they come back empty.
    pub fn to_planned(
        &self,
        hand_index: usize,
        hand: &Hand,
        run_gravity: &Vector3<f64>,
    ) -> Option<PlannedGrasp> {
        let contacts = self
            .contacts
            .iter()
            .map(|c| {
                Some(PlannedContact { point: c.point, normal: c.normal, link: hand.link_index(&c.link)? })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(PlannedGrasp {
            id: self.rank as u64,
            hand: hand_index,
            side: hand.side,
            half: self.half,
            rest: self.rest,
            preshape: self.preshape.clone(),
            palm_pose: self.palm_pose,
            start_pose: self.start_pose,
            start_dofs: self.start_dofs.clone(),
            approach: self.approach,
            dofs: self.dofs.clone(),
            contacts,
            epsilon: self.epsilon,
            epsilon_upper: self.epsilon_upper,
            volume: self.volume,
            gravity: self.gravity(run_gravity),
            forces: self.forces.clone(),
            resisted_force: self.resisted_force,
            resisted_torque: self.resisted_torque,
            planned_disturbance: self.planned_disturbance,
            torques: self.torques.clone(),
            theta_ref: self.theta_ref.clone(),
            stable_planes: self.stable_planes.clone(),
            regrasp_pairs: self.regrasp_pairs.clone(),
            bimanual_pairs: Vec::new(),
            plane_grips: self.plane_grips.clone(),
        })
    }
}

//! The automatic grasp planner: candidates sampled on the object's superquadrics, simulated,
//! analysed, filtered by the teacher's constraints, ranked and deduplicated.
//!
//! In: a [`Problem`] (a [`PlanObject`], the [`PlanHand`]s, the annotations, [`PlanOptions`]), a
//! [`CancelToken`] and a sink. Out: the sink receives [`PlanEvent`]s (grasps added to and
//! removed from the current best set, progress) as chunks of candidates finish; [`plan`]
//! returns the final [`PlanResult`], the same for a seed whatever the thread count.
//!
//! Layout: [`candidates`] (approach starts on the superquadrics), [`evaluate`] (one candidate:
//! simulation, constraints, quality), [`select`] (ranking, near-duplicates, best N),
//! [`tables`] (stable-plane feasibility), [`finish`] (forces, torques, θ_ref of kept grasps),
//! [`prepared`] (the shared object and hand data). Choices: `docs/conventions.md`.

pub mod antipodal;
pub mod candidates;
pub mod evaluate;
pub mod finish;
pub mod grip;
pub mod kept;
pub mod plane_grips;
pub mod prepared;
pub mod rests;
pub mod run;
pub mod runs;
pub mod select;
pub mod tables;
pub mod threads;

pub use prepared::{PlanHand, PlanObject, PrepareError};
pub use run::plan;

use crate::grasp::hand::Side;
use crate::grasp::sim::SimOptions;
use crate::semantics::annotation::Annotation;
use nalgebra::{Isometry3, Point3, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Planner settings. Defaults: `docs/conventions.md` ("Planner").
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Candidates per hand (per hand and half in bimanual mode).
    pub candidates: usize,
    /// Preshapes to try (names); empty: all of each hand's preshapes.
    pub preshapes: Vec<String>,
    /// Roll angles about the approach per start point.
    pub rolls: usize,
    /// Distance (m) of the palm centre from the superquadric surface at the start.
    pub standoff: f64,
    /// Grasps kept per hand (and half) at most.
    pub max_grasps: usize,
    /// Grasps with epsilon at or below this are dropped.
    pub min_epsilon: f64,
    /// Friction coefficient; `None`: from the hand's and the object's materials.
    pub friction: Option<f64>,
    /// Material assumed for objects that name none.
    pub default_material: String,
    /// Edges of the linearised friction cones.
    pub cone_edges: usize,
    /// Object mass (kg); `None`: the object model's.
    pub mass: Option<f64>,
    /// Disturbance force (N) the grip must resist in any direction; `None`: the weight.
    pub disturbance: Option<f64>,
    /// The commanded contact forces stay inside cones of friction μ·(1 − margin).
    pub cone_margin: f64,
    /// Grasps whose grip is planned for less than this fraction of the disturbance set are
    /// dropped (`disturbance_below_minimum`); 0 (the default) keeps every grip.
    pub min_planned: f64,
    /// What ranks the kept grasps.
    pub rank: Rank,
    /// Gravity (m/s², object frame).
    pub gravity: Vector3<f64>,
    /// Seed of the candidate sampling.
    pub seed: u64,
    /// Record on which stable planes (table under the object) each grasp is feasible.
    pub stable_planes: bool,
    /// Bimanual: this middle plane is an obstacle; left hands grasp its positive side, right
    /// hands the other.
    pub bimanual: Option<usize>,
    /// Near-duplicate thresholds.
    pub dedup: Dedup,
    /// Simulation settings.
    pub sim: SimOptions,
    /// Candidates per streamed update.
    pub chunk: usize,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            candidates: 2000,
            preshapes: Vec::new(),
            rolls: 4,
            standoff: 0.05,
            max_grasps: 300,
            min_epsilon: 1e-3,
            friction: None,
            default_material: "plastic".into(),
            cone_edges: 8,
            mass: None,
            disturbance: None,
            cone_margin: 0.2,
            min_planned: 0.0,
            rank: Rank::Epsilon,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            seed: 1,
            stable_planes: false,
            bimanual: None,
            dedup: Dedup::default(),
            sim: SimOptions::default(),
            chunk: 64,
        }
    }
}

/// What ranks the kept grasps (higher first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rank {
    /// The Ferrari–Canny epsilon.
    #[default]
    Epsilon,
    /// The disturbance force resisted in every direction under the grasp's θ_ref.
    Disturbance,
}

/// Two grasps of the same hand are near-duplicates when all three are within bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dedup {
    /// Palm positions (m).
    pub position: f64,
    /// Palm orientations (rad).
    pub angle: f64,
    /// Every DOF (rad or m).
    pub dofs: f64,
}

impl Default for Dedup {
    fn default() -> Self {
        Dedup { position: 5e-3, angle: 10f64.to_radians(), dofs: 0.05 }
    }
}

/// What to plan.
#[derive(Debug, Clone)]
pub struct Problem<'a> {
    /// The object.
    pub object: &'a PlanObject,
    /// The hands.
    pub hands: &'a [PlanHand],
    /// The teacher's primitives.
    pub annotations: &'a [Annotation],
    /// Settings.
    pub options: PlanOptions,
}

/// Cancellation by generation: a token is cancelled once the shared counter moves past the
/// generation it was made for (a newer run was started, or [`CancelToken::cancel`]).
#[derive(Debug, Clone)]
pub struct CancelToken {
    counter: Arc<AtomicU64>,
    generation: u64,
}

impl Default for CancelToken {
    fn default() -> Self {
        CancelToken::new()
    }
}

impl CancelToken {
    /// A token of its own counter.
    pub fn new() -> CancelToken {
        CancelToken { counter: Arc::new(AtomicU64::new(0)), generation: 0 }
    }

    /// A token for generation `generation` of a shared counter.
    pub fn for_generation(counter: Arc<AtomicU64>, generation: u64) -> CancelToken {
        CancelToken { counter, generation }
    }

    /// Cancels this token (and every other of its generation).
    pub fn cancel(&self) {
        self.counter.fetch_max(self.generation + 1, Ordering::SeqCst);
    }

    /// Whether it is cancelled.
    pub fn is_cancelled(&self) -> bool {
        self.counter.load(Ordering::Relaxed) != self.generation
    }
}

/// Which half of a middle plane a bimanual grasp holds (`positive` / `negative` in JSON and in
/// the database's `grasps.half` column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Half {
    /// `(p − center)·normal > 0` (the left hand's).
    Positive,
    /// The other (the right hand's).
    Negative,
}

impl Half {
    /// `positive` or `negative`.
    pub fn name(self) -> &'static str {
        match self {
            Half::Positive => "positive",
            Half::Negative => "negative",
        }
    }

    /// The half a name spells, if any.
    pub fn from_name(name: &str) -> Option<Half> {
        [Half::Positive, Half::Negative].into_iter().find(|h| h.name() == name)
    }
}

/// A contact of a planned grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedContact {
    /// On the object surface (object frame).
    pub point: Point3<f64>,
    /// Unit normal into the object.
    pub normal: Vector3<f64>,
    /// The link's index in the hand.
    pub link: usize,
}

/// A grasp the planner keeps.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedGrasp {
    /// The candidate's index (unique within a run; ties are broken by it).
    pub id: u64,
    /// Index into [`Problem::hands`].
    pub hand: usize,
    /// The hand's side.
    pub side: Side,
    /// Bimanual: the half it grasps.
    pub half: Option<Half>,
    /// With stable planes: the resting pose it was planned for, with that table as an
    /// obstacle: the stable plane and the roll (rad) about a rolling family's axis.
    pub rest: Option<(usize, f64)>,
    /// The preshape's name.
    pub preshape: String,
    /// The palm pose at the grasp (object frame).
    pub palm_pose: Isometry3<f64>,
    /// Where the approach started (after any back-off), palm pose.
    pub start_pose: Isometry3<f64>,
    /// The preshape's DOF values (at the start).
    pub start_dofs: Vec<f64>,
    /// Approach direction (unit, object frame).
    pub approach: Vector3<f64>,
    /// DOF values at contact.
    pub dofs: Vec<f64>,
    /// Contacts on the object.
    pub contacts: Vec<PlannedContact>,
    /// Epsilon (Q1).
    pub epsilon: f64,
    /// Exact-cone upper bound of epsilon.
    pub epsilon_upper: f64,
    /// Wrench-hull volume (computed for kept grasps).
    pub volume: f64,
    /// The gravity (m/s², object frame) the grip holds the object against: the plan's, or for
    /// a grasp planned for a resting pose the plan's magnitude along that pose's table normal.
    pub gravity: Vector3<f64>,
    /// The commanded contact forces (N, object frame): they hold the weight with margin and
    /// resist the disturbance (`docs/conventions.md`, "Grip").
    pub forces: Vec<[f64; 3]>,
    /// The disturbance force (N) resisted in every direction under θ_ref.
    pub resisted_force: f64,
    /// The disturbance torque (N·m, about the centre of mass) resisted in every direction.
    pub resisted_torque: f64,
    /// The fraction of the disturbance the forces were planned for (1: all of it).
    pub planned_disturbance: f64,
    /// Joint torques per DOF (N·m or N), gravity compensation included, within the limits.
    pub torques: Vec<f64>,
    /// Impedance reference per DOF.
    pub theta_ref: Vec<f64>,
    /// Stable planes (indices) on which the grasp is feasible.
    pub stable_planes: Vec<usize>,
    /// Stable-plane pairs `[K, L]` (K < L) it is feasible on together: regrasps.
    pub regrasp_pairs: Vec<[usize; 2]>,
    /// Bimanual partners: indices into the final grasp list.
    pub bimanual_pairs: Vec<usize>,
    /// Its grip for each stable plane it is feasible on (with tables under the stable planes;
    /// [`plane_grips`]): what the robot's query answers for the object resting there.
    pub plane_grips: Vec<plane_grips::PlaneGrip>,
}

/// What the sink hears.
#[derive(Debug, Clone)]
pub enum PlanEvent {
    /// A grasp joined the current best set.
    Added(Arc<PlannedGrasp>),
    /// The grasp of this id left it (beaten, or a near-duplicate of a better one).
    Removed(u64),
    /// Candidates done so far.
    Progress {
        /// Evaluated candidates.
        done: usize,
        /// All candidates.
        total: usize,
        /// Force-closure grasps found so far.
        force_closure: usize,
    },
}

/// Counts of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanStats {
    /// Mean CPU time per candidate (simulation and analysis), ms.
    pub per_candidate_ms: f64,
    /// Time-of-contact queries, all candidates.
    pub toc_queries: u64,
    /// Mean advancement iterations per query.
    pub ca_iterations_mean: f64,
    /// Rejected candidates by reason.
    pub rejections: BTreeMap<String, usize>,
    /// Seconds to the first force-closure grasp.
    pub first_grasp_seconds: Option<f64>,
    /// Seconds to the 300th force-closure grasp.
    pub grasp_300_seconds: Option<f64>,
    /// Superquadric parts sampled.
    pub superquadrics: usize,
    /// With stable planes: the counts of each resting pose (all hand runs together), in the
    /// order of [`PlanObject::rests`].
    pub per_rest: Vec<RestStats>,
}

impl PlanStats {
    /// Counts a rejected candidate by its reason, and for its resting pose, if it has one.
    pub(crate) fn reject(&mut self, why: &str, rest: Option<usize>) {
        *self.rejections.entry(why.into()).or_default() += 1;
        if let Some(rs) = rest.and_then(|r| self.per_rest.get_mut(r)) {
            *rs.rejections.entry(why.into()).or_default() += 1;
        }
    }
}

/// The counts of one resting pose.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RestStats {
    /// The stable plane.
    pub plane: usize,
    /// The roll about a rolling family's axis (rad).
    pub roll: f64,
    /// Candidates evaluated.
    pub candidates: usize,
    /// Force-closure grasps meeting every constraint (a grip is checked only for the grasps
    /// that rank into the kept set: [`kept`]).
    pub force_closure: usize,
    /// Kept grasps.
    pub kept: usize,
    /// Rejected candidates by reason.
    pub rejections: BTreeMap<String, usize>,
}

/// The result of a run.
#[derive(Debug, Clone)]
pub struct PlanResult {
    /// Candidates evaluated.
    pub candidates: usize,
    /// Of them, force-closure grasps meeting every constraint (the grip's torque limits are
    /// checked only for the grasps that rank into the kept set: [`kept`]; `torque_limit`,
    /// `cannot_hold_weight` and `disturbance_below_minimum` count those refused).
    pub force_closure: usize,
    /// Wall time (s).
    pub seconds: f64,
    /// Torque radius used (m).
    pub torque_radius: f64,
    /// Friction used per hand.
    pub friction: Vec<f64>,
    /// Counts.
    pub stats: PlanStats,
    /// The kept grasps, best first.
    pub grasps: Vec<PlannedGrasp>,
    /// Whether the run was cancelled (the grasps are then those found so far).
    pub cancelled: bool,
}

/// Bad input to the planner.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A setting or input that cannot be planned with.
    #[error("{0}")]
    Input(String),
}

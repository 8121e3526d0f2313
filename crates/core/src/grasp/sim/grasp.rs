//! What a simulated grasp candidate takes and gives: [`GraspStart`] in, [`SimulatedGrasp`]
//! (contacts, final DOFs and link poses, [`Failure`], [`SimStats`]) out.

use super::contacts::SimContact;
use super::motion::Spin;
use nalgebra::{Isometry3, Vector3};
use std::time::Duration;

/// Where and how a grasp starts.
#[derive(Debug, Clone)]
pub struct GraspStart {
    /// The palm frame in the object frame.
    pub palm_pose: Isometry3<f64>,
    /// DOF values (the preshape); clamped into the limits.
    pub dofs: Vec<f64>,
    /// Approach direction in the object frame; `None`: the hand's approach direction.
    pub approach: Option<Vector3<f64>>,
    /// Optional rotation while approaching (radians per metre travelled).
    pub spin: Option<Spin>,
    /// How far (m) past the start the approach travels at most; reaching it without a touch
    /// is not a miss: the fingers close there (a gripper placed around an antipodal pair).
    /// `None`: until the first touch, past the whole object.
    pub depth: Option<f64>,
}

/// Why a candidate was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The hand still collides after backing off this far (m).
    StartsInCollision {
        /// How far it backed off.
        backoff: f64,
    },
    /// The approach touched an obstacle before the object.
    ObstacleFirst {
        /// The obstacle's name.
        obstacle: String,
        /// The link that touched it.
        link: String,
    },
    /// The approach passed the object without touching it.
    MissedObject,
    /// A query ran out of iterations.
    Stalled,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::StartsInCollision { backoff } => {
                write!(
                    f,
                    "the hand collides at its start pose even after backing off {:.1} mm",
                    backoff * 1e3
                )
            }
            Failure::ObstacleFirst { obstacle, link } => {
                write!(f, "link {link:?} touched obstacle {obstacle:?} before the object")
            }
            Failure::MissedObject => write!(f, "the approach passed the object without touching it"),
            Failure::Stalled => write!(f, "a time-of-contact query did not converge"),
        }
    }
}

/// A link touching an obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleContact {
    /// The link.
    pub link: usize,
    /// The obstacle's index in the scene.
    pub obstacle: usize,
    /// Their gap (m).
    pub distance: f64,
}

/// Counts of one simulation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimStats {
    /// Time-of-contact queries (the approach and every closing motion).
    pub toc_queries: u32,
    /// Advancement iterations over all queries.
    pub iterations: u32,
    /// Distance queries (including contact collection).
    pub distance_queries: u32,
    /// How far the hand backed off at the start (m): how far behind the start it touched.
    pub backoff: f64,
    /// How far behind the start (m) the approach began (0 when the start was free).
    pub began_behind: f64,
    /// How far (m) the hand lifted off the scene's table while closing (0 without a table).
    pub lifted: f64,
    /// Wall time.
    pub elapsed: Duration,
}

impl SimStats {
    /// Mean iterations per query.
    pub fn iterations_per_query(&self) -> f64 {
        if self.toc_queries == 0 { 0.0 } else { f64::from(self.iterations) / f64::from(self.toc_queries) }
    }
}

/// The outcome of one simulated grasp.
#[derive(Debug, Clone)]
pub struct SimulatedGrasp {
    /// The palm frame in the object frame at the end of the approach.
    pub palm_pose: Isometry3<f64>,
    /// Final DOF values.
    pub dofs: Vec<f64>,
    /// Every link's pose in the object frame.
    pub link_poses: Vec<Isometry3<f64>>,
    /// Contacts on the object.
    pub contacts: Vec<SimContact>,
    /// Links touching obstacles.
    pub obstacle_contacts: Vec<ObstacleContact>,
    /// Links touching other fingers' links: `(moving link, other link)`.
    pub finger_contacts: Vec<(usize, usize)>,
    /// Why the candidate failed, if it did.
    pub failure: Option<Failure>,
    /// Counts.
    pub stats: SimStats,
}

//! What a query answers: the [`Answer`]s, the grasps turned down with their [`Reason`], and
//! the time each phase took.

use super::Phase;
use nalgebra::Isometry3;
use std::time::Duration;

/// One answer.
#[derive(Debug, Clone)]
pub struct Answer {
    /// The stored grasp's rank.
    pub rank: usize,
    /// Palm at the grasp, world frame.
    pub palm_pose: Isometry3<f64>,
    /// Palm at the start, world frame.
    pub start_pose: Isometry3<f64>,
    /// The commanded contact forces (N, world frame) under the world gravity.
    pub forces: Vec<[f64; 3]>,
    /// The servo torques τ = Jᵀf + g(θ) under the world gravity, per DOF.
    pub torques: Vec<f64>,
    /// θ_ref = θ + K⁻¹τ for those torques.
    pub theta_ref: Vec<f64>,
    /// The disturbance force (N) resisted in every direction.
    pub resisted_force: f64,
    /// The disturbance torque (N·m) resisted in every direction.
    pub resisted_torque: f64,
}

/// Why a grasp was turned down.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Reason {
    /// Another hand, side, not validated, or not feasible on the regrasp pair.
    Filter {
        /// Which filter.
        filter: &'static str,
    },
    /// The hand of the database is missing.
    NoHand,
    /// A contact lies in, or the hand's motion comes near, a primitive the task avoids.
    Avoid {
        /// The primitive.
        primitive: String,
        /// `None`: a contact lies in it.
        phase: Option<Phase>,
    },
    /// No contact lies on a primitive with a tag the task touches.
    Touch {
        /// The tag.
        tag: String,
    },
    /// An obstacle of the scene (or the table) is in the way with the object at the pose.
    Blocked {
        /// The obstacle.
        obstacle: String,
        /// Where.
        phase: Phase,
    },
    /// An obstacle is in the way with the object put down at the place pose.
    Place {
        /// The obstacle.
        obstacle: String,
        /// Where.
        phase: Phase,
    },
    /// Clear, but `limit` better grasps answered first (with `explain` only).
    Limit,
    /// No forces hold the weight under the world gravity.
    Grip {
        /// The grip's error.
        error: String,
    },
}

/// A grasp turned down.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Rejected {
    /// Its rank.
    pub rank: usize,
    /// Why.
    #[serde(flatten)]
    pub reason: Reason,
}

/// The time each phase of a query took (CPU time, summed over the threads that checked grasps
/// side by side).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Phases {
    /// Filters and the epsilon order.
    pub select: Duration,
    /// The task's tags (to touch, to avoid).
    pub avoid: Duration,
    /// The scene and the place ([`clear::check`]).
    pub clear: Duration,
    /// The grips ([`regrip::regrip`]).
    pub grip: Duration,
}

/// The answers, the grasps turned down (all of them with `explain`, else those met on the
/// way), and the phases' times.
#[derive(Debug, Clone, Default)]
pub struct Answers {
    /// Best epsilon first.
    pub answers: Vec<Answer>,
    /// In the order they were tried.
    pub rejected: Vec<Rejected>,
    /// Times.
    pub phases: Phases,
}

//! Grasp simulation: the hand approaches the object and closes its fingers; every motion is
//! a time-of-contact query by conservative advancement.
//!
//! In: a [`Hand`](crate::grasp::hand::Hand) (as a [`HandBody`]), a [`Scene`] (the object's
//! [`ObjectShape`] and obstacles), a start palm pose, a preshape and an approach direction.
//! Out: a [`SimulatedGrasp`]: contacts on the object (point, normal into the object, link,
//! finger, gap), obstacle and finger-finger contacts, the final DOF values and link poses, a
//! failure reason where there is one, and the counts (queries, iterations, distance queries,
//! time). Conventions: `docs/conventions.md` (closing rule, contacts, counting).
//!
//! Layout: [`object`] and [`scene`] build the static geometry (on [`simplify`]'s collision
//! surface, checked by [`within`]'s grid), [`body`] the hand's convex
//! pieces and reach bounds, [`motion`] the motions and their speed bounds, [`advance`] the
//! advancement loop (one piece against one item in `pair`, certified gaps in [`distance`] by
//! [`gjk`] on vertex sets or parry), [`cast`] the same query by parry's nonlinear shape cast
//! (the baseline),
//! [`proxy`] the detailed pieces' proxies and [`proxy_cache`] their cache on disk,
//! [`contacts`] the contact points, [`overlap`] whether a placed hand overlaps the object,
//! [`simulate`](mod@simulate) the approach-and-close algorithm.

pub mod advance;
pub mod body;
pub mod cast;
mod climb;
mod cluster;
pub mod contacts;
pub mod convert;
pub mod distance;
pub mod gjk;
pub mod grasp;
pub mod motion;
pub mod object;
pub mod overlap;
pub mod pad;
mod pair;
mod phases;
pub use phases::{LIFT_STEP, MAX_LIFT};
pub mod planar;
mod proof;
pub mod proxy;
pub mod proxy_cache;
pub mod scene;
pub mod simplify;
pub mod simulate;
pub mod toc;
pub mod within;

pub use body::HandBody;
pub use contacts::SimContact;
pub use object::ObjectShape;
pub use scene::{Obstacle, Scene, Table};
pub use simulate::{
    Failure, GraspStart, SimStats, SimulatedGrasp, default_dofs, default_palm_pose, simulate,
    simulate_lifting,
};

/// Bad input to the simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A value that cannot be simulated, with what is wrong.
    #[error("{0}")]
    Input(String),
}

/// How time-of-contact queries are answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TocEngine {
    /// semgrasp's articulated conservative advancement.
    #[default]
    Advancement,
    /// parry's nonlinear shape cast, one rigid motion per link (exact only for links moved by
    /// one joint): the comparison baseline.
    ParryCast,
}

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Contact threshold τ (m): a link within τ of something touches it.
    pub threshold: f64,
    /// Object clusters nearer than this (m; 2τ at least) are replaced by their triangles.
    pub switch_distance: f64,
    /// How far (m) the hand may back off along the approach when it starts in collision;
    /// `None`: as far as it takes to clear the object's bounding sphere.
    pub max_backoff: Option<f64>,
    /// Iterations per query at most.
    pub max_iterations: u32,
    /// How far (m) the palm may travel; `None`: until it has passed the whole object.
    pub approach_distance: Option<f64>,
    /// The time-of-contact engine.
    pub engine: TocEngine,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            threshold: 1e-4,
            switch_distance: 2e-4,
            max_backoff: None,
            max_iterations: 400,
            approach_distance: None,
            engine: TocEngine::Advancement,
        }
    }
}

//! Where the newest planner run stands, as the app shows it: its state and its grasps as they
//! stream in.

use semgrasp_core::grasp::planner::{PlanResult, PlannedGrasp};
use std::sync::Arc;
use std::time::Instant;

/// Where the current run stands.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    /// Waiting for the debounce or the worker.
    Queued,
    /// Searching.
    Running,
    /// Finished.
    Done,
    /// Failed with a message.
    Failed(String),
}

/// The newest generation's grasps as they stream in.
#[derive(Debug, Clone)]
pub struct RunView {
    /// Generation shown.
    pub generation: u64,
    /// State.
    pub state: RunState,
    /// Grasps so far (final set once done), best first.
    pub grasps: Vec<Arc<PlannedGrasp>>,
    /// (done, total, force closure).
    pub progress: (usize, usize, usize),
    /// The finished result.
    pub result: Option<Arc<PlanResult>>,
    /// When the edit that asked for it was made.
    pub asked: Instant,
    /// Seconds from the edit to the first grasp.
    pub first_grasp: Option<f64>,
    /// Runs cancelled by newer edits so far.
    pub cancelled: usize,
    /// Generations the worker reported cancelled.
    pub cancelled_generations: Vec<u64>,
}

impl RunView {
    /// A generation just asked for, carrying the cancellation counts so far.
    pub(super) fn queued(generation: u64, cancelled: usize, cancelled_generations: Vec<u64>) -> RunView {
        RunView {
            generation,
            state: RunState::Queued,
            grasps: Vec::new(),
            progress: (0, 0, 0),
            result: None,
            asked: Instant::now(),
            first_grasp: None,
            cancelled,
            cancelled_generations,
        }
    }
}

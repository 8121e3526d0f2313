//! Where the newest planner run stands, as the app shows it: its state and its grasps as they
//! stream in, and how the worker's events change it.
//!
//! In: the worker's events ([`WorkerEvent`]), applied at [`App::sync`]. Out: the [`RunView`] of
//! the newest generation (events of older ones only count their cancellations) and, when a run
//! finishes, its grasps written to the attached database.

use super::App;
use crate::worker::WorkerEvent;
use semgrasp_core::grasp::planner::{PlanEvent, PlanResult, PlannedGrasp};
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

impl App {
    /// Applies one worker event (from [`App::sync`]).
    pub(super) fn on_event(&mut self, e: WorkerEvent) {
        if let WorkerEvent::Cancelled(g) = e {
            self.run.cancelled_generations.push(g);
        }
        if e.generation() != self.run.generation {
            return;
        }
        match e {
            WorkerEvent::Started(..) => self.run.state = RunState::Running,
            WorkerEvent::Plan(_, PlanEvent::Added(g)) => {
                if self.run.first_grasp.is_none() {
                    self.run.first_grasp = Some(self.run.asked.elapsed().as_secs_f64());
                }
                let at = self
                    .run
                    .grasps
                    .partition_point(|h| h.epsilon > g.epsilon || (h.epsilon == g.epsilon && h.id < g.id));
                self.run.grasps.insert(at, g);
            }
            WorkerEvent::Plan(_, PlanEvent::Removed(id)) => self.run.grasps.retain(|g| g.id != id),
            WorkerEvent::Plan(_, PlanEvent::Progress { done, total, force_closure }) => {
                self.run.progress = (done, total, force_closure)
            }
            WorkerEvent::Finished(_, result) => {
                self.run.grasps = result.grasps.iter().cloned().map(Arc::new).collect();
                self.run.state = RunState::Done;
                self.run.result = Some(result);
                self.save_grasps();
            }
            WorkerEvent::Cancelled(_) => {}
            WorkerEvent::Failed(_, message) => self.run.state = RunState::Failed(message),
        }
    }
}

//! The teacher's editable document (annotations and planner settings) and its undo history.
//!
//! In: edits as whole new documents. Out: the current document, undo and redo. Every edit
//! pushes the previous document, so undo restores exactly what was there (and a replan of it
//! gives exactly the grasps it had, the planner being deterministic for a seed).

use semgrasp_core::grasp::planner::PlanOptions;
use semgrasp_core::semantics::annotation::Annotation;
use semgrasp_core::semantics::obb::Plane;

/// Which hands plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SideChoice {
    /// The right hand.
    Right,
    /// The left hand.
    Left,
    /// Both.
    Both,
}

/// The planner settings the teacher chooses.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// Hand family (`sah`) or a built-in hand's name.
    pub hand: String,
    /// Sides.
    pub side: SideChoice,
    /// Preshapes to use (empty: all).
    pub preshapes: Vec<String>,
    /// Friction coefficient (None: from the material table).
    pub friction: Option<f64>,
    /// Tables under every stable plane.
    pub stable_planes: bool,
    /// Bimanual on this middle plane (0–2: across the box's longest, middle, shortest axis).
    pub bimanual: Option<usize>,
    /// Middle planes the teacher moved or turned (None: the bounding box's own).
    pub middle_planes: [Option<Plane>; 3],
    /// Candidates per hand.
    pub candidates: usize,
    /// Grasps kept per hand and side.
    pub max_grasps: usize,
    /// The object's mass in kg as the teacher states it (None: the model's, from the file or
    /// the material table); the planner's grip holds it, and saving stores it.
    pub mass: Option<f64>,
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            hand: "sah".into(),
            side: SideChoice::Right,
            preshapes: Vec::new(),
            friction: None,
            stable_planes: false,
            bimanual: None,
            middle_planes: [None, None, None],
            candidates: 600,
            max_grasps: 100,
            mass: None,
        }
    }
}

impl PlanSettings {
    /// The planner options these settings mean (everything else at its default).
    pub fn options(&self) -> PlanOptions {
        PlanOptions {
            candidates: self.candidates,
            max_grasps: self.max_grasps,
            preshapes: self.preshapes.clone(),
            friction: self.friction,
            stable_planes: self.stable_planes,
            bimanual: self.bimanual.map(|i| i.min(2)),
            mass: self.mass,
            // Small chunks: the first grasps reach the viewport after 16 candidates, not 64
            // (the set is the same for any chunk size: it is merged in candidate order).
            chunk: 16,
            ..PlanOptions::default()
        }
    }
}

pub use semgrasp_core::semantics::manual_plane::ManualPlane;

/// What the teacher edits.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Document {
    /// Semantic primitives.
    pub annotations: Vec<Annotation>,
    /// Stable planes modelled by hand: edits of computed planes (`replaces`) and new ones.
    pub planes: Vec<ManualPlane>,
    /// Planner settings.
    pub settings: PlanSettings,
}

/// Undo and redo stacks of whole documents.
#[derive(Debug, Clone, Default)]
pub struct History {
    undo: Vec<Document>,
    redo: Vec<Document>,
}

/// Undo steps kept.
pub const UNDO_DEPTH: usize = 200;

impl History {
    /// Records `previous` before an edit; clears the redo stack.
    pub fn record(&mut self, previous: Document) {
        self.undo.push(previous);
        if self.undo.len() > UNDO_DEPTH {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// The document before the last edit, with `current` kept for redo.
    pub fn undo(&mut self, current: &Document) -> Option<Document> {
        let d = self.undo.pop()?;
        self.redo.push(current.clone());
        Some(d)
    }

    /// The document the last undo left, with `current` kept for undo.
    pub fn redo(&mut self, current: &Document) -> Option<Document> {
        let d = self.redo.pop()?;
        self.undo.push(current.clone());
        Some(d)
    }

    /// Whether there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_and_redo_walk_the_edits_back_and_forth() {
        let mut h = History::default();
        let a = Document::default();
        let mut b = a.clone();
        b.settings.candidates = 10;
        let mut c = b.clone();
        c.settings.bimanual = Some(1);
        h.record(a.clone());
        h.record(b.clone());
        assert_eq!(h.undo(&c), Some(b.clone()));
        assert_eq!(h.undo(&b), Some(a.clone()));
        assert_eq!(h.undo(&a), None);
        assert_eq!(h.redo(&a), Some(b.clone()));
        // A new edit drops the redo stack.
        h.record(b.clone());
        assert!(!h.can_redo());
    }
}

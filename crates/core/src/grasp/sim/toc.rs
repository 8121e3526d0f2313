//! The answer of a time-of-contact query: the time reached, what the moving links touch there,
//! and the counts. Made by [`super::advance`] (and the parry baseline, [`super::cast`]), read by
//! the clusters' evaluation, the approach-and-close algorithm and the contact collection.

/// What a link touched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Touched {
    /// The object, at this triangle.
    Object(u32),
    /// The obstacle with this index.
    Obstacle(usize),
    /// The link with this index.
    Link(usize),
}

/// A moving link within the threshold of something at the time of contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// The moving link.
    pub link: usize,
    /// What it touches.
    pub what: Touched,
    /// Their distance (0 when they overlap).
    pub distance: f64,
}

/// Result of one time-of-contact query.
#[derive(Debug, Clone, Default)]
pub struct Toc {
    /// Motion time reached.
    pub time: f64,
    /// What the moving links touch there (empty when the motion ran to its end).
    pub touches: Vec<Touch>,
    /// Rounds of distance evaluations.
    pub iterations: u32,
    /// Distance queries made.
    pub distance_queries: u32,
    /// Whether the iteration cap stopped it.
    pub stalled: bool,
}

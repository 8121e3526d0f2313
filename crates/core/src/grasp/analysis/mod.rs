//! Grasp analysis: what a robot needs from a set of contacts.
//!
//! In: contacts on the object (points, inward normals), the centre of mass, the torque radius,
//! friction, the contact model. Out: the Ferrari–Canny epsilon (fast and qhull reference), its
//! exact-cone upper bound, the hull volume, the force-closure verdict, optimal contact forces
//! (clarabel), and joint torques and impedance references for a hand.

pub mod contact;
pub mod forces;
pub mod grip;
pub mod hull6;
pub mod quality;
pub mod report;
pub mod torques;
pub mod wrench;

pub use contact::{Contact, ContactModel};
pub use quality::{Degenerate, Quality, epsilon, hull_volume};
pub use wrench::WrenchSpace;

/// Invalid analysis input. The message names the field.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// A field is missing, not finite, or out of range.
    #[error("{0}")]
    Input(String),
}

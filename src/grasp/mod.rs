//! Grasping: hand models and kinematics (and, in later layers, collision, closing simulation,
//! quality and the planner).
//!
//! In: hand descriptions (URDF + sidecar, GraspIt! XML) and object models from
//! [`crate::semantics`]. Out: hands with forward kinematics and Jacobians.

pub mod analysis;
pub mod hand;
pub mod sim;

//! Grasping: hand models and kinematics, grasp simulation (collision, approach and closing),
//! grasp analysis (quality, forces, torques), and, in a later layer, the planner.
//!
//! In: hand descriptions (URDF + sidecar, GraspIt! XML) and object models from
//! [`crate::semantics`]. Out: hands with forward kinematics and Jacobians, simulated grasps
//! with their contacts, and their quality and forces.

pub mod analysis;
pub mod hand;
pub mod sim;

//! Grasping: hand models and kinematics, grasp simulation (collision, approach and closing),
//! grasp analysis (quality, forces, torques), superquadric decomposition, and the planner.
//!
//! In: hand descriptions (URDF + sidecar, GraspIt! XML) and object models from
//! [`crate::semantics`]. Out: hands with forward kinematics and Jacobians, simulated grasps
//! with their contacts, their quality and forces, and planned grasp sets.

pub mod analysis;
pub mod hand;
pub mod planner;
pub mod query;
pub mod rng;
pub mod sim;
pub mod stored;
pub mod superquadric;

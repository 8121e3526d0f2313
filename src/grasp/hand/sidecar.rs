//! The sidecar: what a grasp planner needs that URDF does not say (`docs/hands.md`).

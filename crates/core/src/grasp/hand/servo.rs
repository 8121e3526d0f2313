//! How a simulator drives a hand's joints: the servo constants the physics check (rapier) and
//! the MJCF export (MuJoCo) share, so that both engines see the same hand.
//!
//! In: a joint's servo stiffness (its DOF's K / m², m the coupling multiplier) and the time
//! step. Out: the joint's damping and armature.

/// Damping of a joint's servo as a time constant (s): damping = this × its stiffness.
pub const DAMPING_SECONDS: f64 = 0.01;

/// A joint's armature (reflected rotor inertia) is its servo stiffness × (this × dt)²: the
/// servo's period then spans at least 2π × this steps even on a link of (almost) no mass (the
/// Robotiq URDF's links have none), which an explicit position gain needs to stay stable and
/// which keeps a stiff servo from overpowering a soft contact on a light link.
pub const ARMATURE_STEPS: f64 = 2.0;

/// The armature (kg·m², or kg for a prismatic joint) of a joint of servo stiffness `stiffness`
/// simulated with time step `dt`.
pub fn armature(stiffness: f64, dt: f64) -> f64 {
    stiffness * (ARMATURE_STEPS * dt).powi(2)
}

//! Superquadrics: the shape abstraction the planner samples its approaches from.
//!
//! In: point clouds (mesh vertices or area-weighted surface samples). Out: fitted
//! [`Superquadric`]s ([`fit`]), a split-and-merge [`Decomposition`] of an object into parts
//! ([`decompose`](mod@decompose)), evenly spaced surface samples with normals ([`sample`]), and
//! the two-way surface distance between a mesh and its parts ([`distance`]).

mod cut;
pub mod decompose;
pub mod distance;
pub mod fit;
mod residual;
pub mod sample;
pub mod shape;

pub use decompose::{DecomposeOptions, Decomposition, Part, SqNode, decompose};
pub use fit::{Fit, FitError, FitOptions, fit};
pub use shape::Superquadric;

use crate::semantics::Mesh;

/// Decomposes a mesh: area-weighted surface samples, then [`decompose`].
pub fn decompose_mesh(mesh: &Mesh, opts: &DecomposeOptions) -> Result<Decomposition, FitError> {
    let pts = sample::mesh_points(mesh, opts.points, opts.seed);
    decompose(&pts, opts)
}

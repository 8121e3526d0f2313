//! The teacher's stable planes on the command line: an annotation file's planes checked against
//! the object they are for, and the effective plane list as the plan JSON gives it.
//!
//! In: manual planes read from a file, the loaded object. Out: the checked planes, or an error
//! naming the file and the plane; [`PlaneJson`] rows.

use anyhow::Context;
use semgrasp_core::semantics::ObjectModel;
use semgrasp_core::semantics::manual_plane::{self, ManualPlane};
use semgrasp_core::semantics::stable::StablePlane;
use serde::Serialize;

/// The manual stable planes of annotation file `path`, each checked against the object (it
/// supports the hull, an edit names a computed plane once).
pub fn checked(
    planes: &[ManualPlane],
    model: &ObjectModel,
    path: &std::path::Path,
) -> anyhow::Result<Vec<ManualPlane>> {
    let p = &model.properties;
    manual_plane::checked_all(planes, &p.stable_planes, &p.hull.vertices, &p.center_of_mass)
        .with_context(|| path.display().to_string())
}

/// A stable plane of the plan.
#[derive(Serialize)]
pub struct PlaneJson {
    normal: [f64; 3],
    point: [f64; 3],
    probability: f64,
    /// The teacher's plane's name, for an edited or added one.
    manual: Option<String>,
}

impl PlaneJson {
    /// Effective plane `k`, `s`, of an object with these `computed` and `manual` planes.
    pub fn new(s: &StablePlane, manual: &[ManualPlane], computed: &[StablePlane], k: usize) -> PlaneJson {
        PlaneJson {
            normal: s.normal.into(),
            point: s.point.into(),
            probability: s.probability,
            manual: manual_plane::name_at(manual, computed.len(), k),
        }
    }
}

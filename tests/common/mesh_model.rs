//! An object model straight from a mesh in metres (no file): the tests' synthetic shapes.
#![allow(
    dead_code,
    clippy::unwrap_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use semgrasp_core::semantics::{LoadOptions, Mesh, ObjectModel, Units};

/// The model of `mesh` (metres) named `name`, loaded with `opts` (units forced to metres, no
/// texture).
pub fn model_from_mesh(name: &str, mesh: Mesh, opts: LoadOptions) -> ObjectModel {
    let opts = LoadOptions { units: Some(Units::M), decode_texture: false, ..opts };
    ObjectModel::from_mesh(
        name.into(),
        mesh,
        std::path::Path::new(name),
        &opts,
        None,
        None,
        Vec::new(),
        std::time::Instant::now(),
    )
    .unwrap()
}

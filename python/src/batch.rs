//! `semgrasp._native.dataset_task` and `merge`: one (object, hand) task of a dataset run
//! (`semgrasp.batch`), planned into its own database shard exactly as `semgrasp db add` then
//! `semgrasp plan --db` would (same fingerprints; a shard whose run is current is skipped), and
//! shards merged into one database ([`semgrasp_store::merge`]).

use crate::plan::Options;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use semgrasp_store::batch::{Outcome, plan_stored, prepare_mesh};
use semgrasp_store::fingerprint::hand_hash;
use semgrasp_store::{Store, StoreError};
use std::path::PathBuf;

/// Plans `mesh` (as object `name`) with `hand` into the shard database `shard`.
#[pyfunction]
#[pyo3(signature = (shard, mesh, name, hand, side, options, mass=None, material=None, threads=None, hand_path=Vec::new()))]
#[expect(clippy::too_many_arguments, reason = "one keyword per task field, as semgrasp.batch passes them")]
pub fn dataset_task<'py>(
    py: Python<'py>,
    shard: PathBuf,
    mesh: PathBuf,
    name: String,
    hand: String,
    side: &str,
    options: Options,
    mass: Option<f64>,
    material: Option<String>,
    threads: Option<usize>,
    hand_path: Vec<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options.to_plan()?;
    let pool = crate::plan::pool(threads)?;
    let db = |e: &(dyn std::error::Error + 'static)| {
        crate::error::with(&format!("database {}", shard.display()), e)
    };
    let outcome = crate::cancel::run(py, "semgrasp-py-task", |token| -> PyResult<Outcome> {
        let hands = crate::plan::family(&hand, side, opts.bimanual.is_some(), &hand_path)?;
        let hashes: Vec<String> =
            hands.iter().map(hand_hash).collect::<Result<_, _>>().map_err(|e| db(&e))?;
        let plan_hands = crate::plan::prepare(hands)?;
        let mut store = Store::open(&shard).map_err(|e| db(&e))?;
        let bytes = std::fs::read(&mesh)
            .map_err(|e| crate::error::msg(format!("{}: cannot read the file: {e}", mesh.display())))?;
        let hash = semgrasp_store::codec::hash(&[&bytes]);
        // The shard is derived data: an object stored from another version of the file (or
        // another mass) is planned again from the file.
        let stored = match store.object(&name) {
            Ok(o) => Some(o),
            Err(StoreError::NoObject(_)) => None,
            Err(e) => return Err(db(&e)),
        };
        let stale = stored.as_ref().is_some_and(|o| {
            o.source_hash != hash || mass.is_some_and(|m| m != o.mass) || material != o.material
        });
        if stale {
            store.remove_object(&name).map_err(|e| db(&e))?;
        }
        if stored.is_none() || stale {
            let (model, d) =
                prepare_mesh(&mesh, mass, material.as_deref()).map_err(|e| crate::error::with("", &e))?;
            store.add_object(&name, &model, &mesh, Some(&d), &[]).map_err(|e| db(&e))?;
        }
        pool.install(|| plan_stored(&mut store, &name, &plan_hands, &hashes, &opts, token, |_| {}))
            .map_err(|e| crate::error::with(&format!("planning {name}"), &e))
    })??;
    let d = PyDict::new(py);
    match outcome {
        Outcome::Planned { grasps, candidates, seconds } => {
            d.set_item("outcome", "planned")?;
            d.set_item("grasps", grasps)?;
            d.set_item("candidates", candidates)?;
            d.set_item("seconds", seconds)?;
        }
        Outcome::Current => d.set_item("outcome", "current")?,
        Outcome::Cancelled => d.set_item("outcome", "cancelled")?,
    }
    Ok(d)
}

/// Merges `shards` into `out` (`semgrasp db merge`).
#[pyfunction]
pub fn merge<'py>(py: Python<'py>, shards: Vec<PathBuf>, out: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let r = crate::cancel::run(py, "semgrasp-py-merge", |_| {
        semgrasp_store::merge::merge(&shards, &out).map_err(|e| crate::error::with("", &e))
    })??;
    let d = PyDict::new(py);
    d.set_item("added", r.added)?;
    d.set_item("already", r.already)?;
    d.set_item("tasks", r.tasks)?;
    Ok(d)
}

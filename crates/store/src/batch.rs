//! Batch planning into a database: one stored object planned and its grasp set replaced, or
//! skipped when its current run is current (`semgrasp plan --db`, and the dataset tasks of
//! `semgrasp.batch`, which must fingerprint alike).
//!
//! In: an open [`Store`], an object's name, the hands (with their content hashes), the planner
//! options, a cancel token and a progress callback. Out: [`Outcome`]; the run and grasps
//! written in one transaction.

use crate::fingerprint::{run_params, stamp};
use crate::grasps::NewRun;
use crate::{ObjectRecord, Store, StoreError, now};
use nalgebra::{Point3, Vector3};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::planner::rests::rests;
use semgrasp_core::grasp::planner::{
    CancelToken, PlanError, PlanEvent, PlanHand, PlanObject, PlanOptions, Problem, RestStats, plan,
};
use semgrasp_core::grasp::sim::ObjectShape;
use semgrasp_core::grasp::superquadric::{DecomposeOptions, decompose_mesh};
use semgrasp_core::semantics::annotation;
use semgrasp_core::semantics::obb::Plane;
use semgrasp_core::semantics::stable::StablePlane;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Why an object could not be planned into the database.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// The database.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The stored object cannot be prepared for the planner.
    #[error("object {object}: {msg}")]
    Object {
        /// Its name.
        object: String,
        /// What is wrong.
        msg: String,
    },
    /// The planner refused.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The object file did not load.
    #[error("loading {}", path.display())]
    Load {
        /// The file.
        path: std::path::PathBuf,
        /// Why (it names the file and the line).
        #[source]
        source: semgrasp_core::semantics::MeshError,
    },
    /// The object's superquadric decomposition failed.
    #[error("decomposing {} into superquadrics", path.display())]
    Decompose {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: semgrasp_core::grasp::superquadric::FitError,
    },
}

/// One resting pose's counts, as the plan JSON and the database's `runs.stats` give them.
#[derive(Debug, Clone, Serialize)]
pub struct RestStatsJson {
    /// The stable plane.
    pub plane: usize,
    /// The roll about a rolling family's axis (degrees).
    pub roll_deg: f64,
    /// Candidates tried.
    pub candidates: usize,
    /// Force closures among them.
    pub force_closure: usize,
    /// Grasps kept.
    pub kept: usize,
    /// Rejections by reason.
    pub rejections: BTreeMap<String, usize>,
}

impl From<&RestStats> for RestStatsJson {
    fn from(p: &RestStats) -> RestStatsJson {
        RestStatsJson {
            plane: p.plane,
            roll_deg: p.roll.to_degrees(),
            candidates: p.candidates,
            force_closure: p.force_closure,
            kept: p.kept,
            rejections: p.rejections.clone(),
        }
    }
}

fn p3(v: &[f64; 3]) -> Point3<f64> {
    Point3::new(v[0], v[1], v[2])
}

/// The planner's view of a stored object (its stored properties, the teacher's stable planes
/// included; the decomposition is recomputed, deterministically, from the stored mesh).
pub fn plan_object(o: &ObjectRecord) -> Result<PlanObject, BatchError> {
    let bad = |msg: String| BatchError::Object { object: o.name.clone(), msg };
    let p = &o.properties;
    let stable_planes: Vec<StablePlane> = o.stable_planes()?.iter().map(crate::planes::to_stable).collect();
    let middle: Vec<Plane> = p
        .middle_planes
        .iter()
        .map(|m| Plane { point: p3(&m.point), normal: Vector3::new(m.normal[0], m.normal[1], m.normal[2]) })
        .collect();
    let middle_planes: [Plane; 3] =
        middle.try_into().map_err(|_| bad("the database holds no 3 middle planes".into()))?;
    let shape = Arc::new(ObjectShape::new(&o.mesh).map_err(|e| bad(e.to_string()))?);
    let center_of_mass = p3(&p.center_of_mass);
    Ok(PlanObject {
        name: o.name.clone(),
        rests: rests(&shape, center_of_mass, &stable_planes),
        shape,
        decomposition: decompose_mesh(&o.mesh, &DecomposeOptions::default())
            .map_err(|e| bad(format!("superquadrics: {e}")))?,
        center_of_mass,
        torque_radius: p.torque_radius,
        mass: o.mass,
        material: o.material.clone(),
        stable_planes,
        middle_planes,
    })
}

/// What [`plan_stored`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// Planned and stored.
    Planned {
        /// Grasps kept.
        grasps: usize,
        /// Candidates tried.
        candidates: usize,
        /// Planner seconds.
        seconds: f64,
    },
    /// The current run has the same fingerprint: nothing done.
    Current,
    /// Cancelled: nothing stored.
    Cancelled,
}

/// Plans object `name` of `store` with `hands` (`hand_hashes` their content hashes,
/// [`crate::fingerprint::hand_hash`]) and replaces its grasp set, unless its current run has the
/// same fingerprint.
pub fn plan_stored(
    store: &mut Store,
    name: &str,
    hands: &[PlanHand],
    hand_hashes: &[String],
    opts: &PlanOptions,
    token: &CancelToken,
    progress: impl FnMut(PlanEvent),
) -> Result<Outcome, BatchError> {
    let o = store.object(name)?;
    let constraints = annotation::file_to_json(&o.annotations, &o.manual_planes);
    let params = stamp(run_params(opts), &o.source_hash, &constraints, hand_hashes);
    if store.grasps(name)?.is_some_and(|(r, _)| r.params["fingerprint"] == params["fingerprint"]) {
        return Ok(Outcome::Current);
    }
    let po = plan_object(&o)?;
    let started = now();
    let problem = Problem { object: &po, hands, annotations: &o.annotations, options: opts.clone() };
    let r = plan(&problem, token, progress)?;
    if r.cancelled {
        return Ok(Outcome::Cancelled);
    }
    let run = NewRun {
        params,
        seed: opts.seed,
        constraints,
        started,
        seconds: r.seconds,
        candidates: r.candidates,
        force_closure: r.force_closure,
        stats: serde_json::json!({
            "per_candidate_ms": r.stats.per_candidate_ms, "toc_queries": r.stats.toc_queries,
            "ca_iterations_mean": r.stats.ca_iterations_mean, "rejections": r.stats.rejections,
            "kept": r.grasps.len(),
            "per_plane": r.stats.per_rest.iter().map(RestStatsJson::from).collect::<Vec<_>>(),
        }),
    };
    let refs: Vec<&Hand> = hands.iter().map(|h| h.hand.as_ref()).collect();
    store.replace_grasps(name, &run, &refs, &r.grasps)?;
    Ok(Outcome::Planned { grasps: r.grasps.len(), candidates: r.candidates, seconds: r.seconds })
}

/// An object file read as `db add` reads it: the model (no texture decoded, `mass` if given,
/// `material` if given: a row of the material table, which spreads the mass) and its superquadric decomposition, ready for [`Store::add_object`].
pub fn prepare_mesh(
    path: &std::path::Path,
    mass: Option<f64>,
    material: Option<&str>,
) -> Result<
    (semgrasp_core::semantics::ObjectModel, semgrasp_core::grasp::superquadric::Decomposition),
    BatchError,
> {
    if let Some(m) = mass.filter(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(BatchError::Object {
            object: path.display().to_string(),
            msg: format!("the mass must be a positive number of kg, not {m}"),
        });
    }
    let material = material
        .map(semgrasp_core::semantics::material::material)
        .transpose()
        .map_err(|e| BatchError::Object { object: path.display().to_string(), msg: e.to_string() })?;
    let opts =
        semgrasp_core::semantics::LoadOptions { decode_texture: false, mass, material, ..Default::default() };
    let model = semgrasp_core::semantics::ObjectModel::load(path, &opts)
        .map_err(|source| BatchError::Load { path: path.to_path_buf(), source })?;
    let d = decompose_mesh(&model.mesh, &DecomposeOptions::default())
        .map_err(|source| BatchError::Decompose { path: path.to_path_buf(), source })?;
    Ok((model, d))
}

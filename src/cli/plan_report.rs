//! The plan's JSON (`plan --json`): the report of a run, its grasps with their contacts, forces
//! and references, and the run's statistics.
//!
//! In: the planner's result, the object and the hands. Out: [`Report`], serialised as
//! `docs/cli.md` lists its fields.

use super::hand::matrix;
use semgrasp_core::grasp::planner::{PlanHand, PlanOptions, PlanResult};
use semgrasp_core::semantics::ObjectModel;
use semgrasp_core::semantics::json::ContactJson;
use semgrasp_store::batch::RestStatsJson;
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Serialize)]
pub(super) struct GraspJson {
    pub(super) hand: String,
    pub(super) side: &'static str,
    /// `--bimanual`: the half of the middle plane it grasps (`positive`, `negative`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) half: Option<&'static str>,
    pub(super) preshape: String,
    pub(super) palm_pose: [[f64; 4]; 4],
    pub(super) start_palm_pose: [[f64; 4]; 4],
    pub(super) start_dofs: Vec<f64>,
    pub(super) approach: [f64; 3],
    pub(super) dofs: Vec<f64>,
    pub(super) contacts: Vec<ContactJson>,
    pub(super) epsilon: f64,
    pub(super) epsilon_upper: f64,
    pub(super) volume: f64,
    pub(super) gravity: [f64; 3],
    pub(super) forces: Vec<[f64; 3]>,
    pub(super) resisted_force: f64,
    pub(super) resisted_torque: f64,
    pub(super) planned_disturbance: f64,
    pub(super) torques: Vec<f64>,
    pub(super) theta_ref: Vec<f64>,
    pub(super) stable_planes: Vec<usize>,
    pub(super) regrasp_pairs: Vec<[usize; 2]>,
    pub(super) bimanual_pairs: Vec<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) rest: Option<RestJson>,
    /// `plan --validate`: the physics check.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) validation: Option<semgrasp_validate::Validation>,
}

/// A resting pose: the stable plane and the roll (degrees) about a rolling family's axis.
#[derive(Serialize)]
pub(super) struct RestJson {
    pub(super) plane: usize,
    pub(super) roll_deg: f64,
}

#[derive(Serialize)]
pub(super) struct StatsJson {
    pub(super) per_candidate_ms: f64,
    pub(super) toc_queries: u64,
    pub(super) ca_iterations_mean: f64,
    pub(super) rejections: BTreeMap<String, usize>,
    pub(super) first_grasp_seconds: Option<f64>,
    pub(super) grasp_300_seconds: Option<f64>,
    pub(super) superquadrics: usize,
    pub(super) decomposition_seconds: f64,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub(super) per_plane: Vec<RestStatsJson>,
}

#[derive(Serialize)]
pub(super) struct Report {
    pub(super) object: String,
    /// The object's file (absolute; or `builtin:mug`) and the unit it was read in: what `validate` loads.
    pub(super) source: String,
    pub(super) units: &'static str,
    pub(super) hands: Vec<String>,
    /// What each hand was loaded from: its built-in name, or the absolute path of the file the
    /// user gave (`--hand PATH`), so that `validate` and `export` reload the same description.
    pub(super) hand_sources: Vec<String>,
    pub(super) candidates: usize,
    pub(super) force_closure: usize,
    pub(super) seconds: f64,
    pub(super) threads: usize,
    pub(super) torque_radius: f64,
    pub(super) friction: Vec<f64>,
    pub(super) mass: f64,
    /// The object's material (the material table's name), if any: what `validate` reloads with.
    pub(super) material: Option<String>,
    pub(super) gravity: [f64; 3],
    pub(super) seed: u64,
    pub(super) cancelled: bool,
    pub(super) stats: StatsJson,
    /// The stable planes the grasps' `stable_planes` index (computed ones, the teacher's edits
    /// in place, then the teacher's new ones).
    pub(super) stable_planes: Vec<super::planes::PlaneJson>,
    pub(super) grasps: Vec<GraspJson>,
}

/// A source that names a file, made absolute (`validate` and `export` read it again from
/// wherever they run); `builtin:` sources as they are.
pub(super) fn absolute(source: &str) -> String {
    let p = std::path::Path::new(source);
    if source.starts_with("builtin:") || !p.is_file() {
        return source.to_string();
    }
    std::fs::canonicalize(p).map_or_else(|_| source.to_string(), |c| c.display().to_string())
}

/// The absolute path of `--hand` where it names a file rather than a built-in hand.
pub(super) fn hand_file(arg: &str) -> Option<String> {
    std::path::Path::new(arg).is_file().then(|| absolute(arg))
}

pub(super) fn report(
    object: &str,
    model: &ObjectModel,
    hands: &[PlanHand],
    r: &PlanResult,
    opts: &PlanOptions,
    mass: f64,
    decomposition_seconds: f64,
) -> Report {
    let grasps = r
        .grasps
        .iter()
        .map(|g| {
            let hand = &hands[g.hand].hand;
            GraspJson {
                hand: hand.name.clone(),
                side: g.side.name(),
                half: g.half.map(|h| h.name()),
                preshape: g.preshape.clone(),
                palm_pose: matrix(&g.palm_pose),
                start_palm_pose: matrix(&g.start_pose),
                start_dofs: g.start_dofs.clone(),
                approach: g.approach.into(),
                dofs: g.dofs.clone(),
                contacts: g
                    .contacts
                    .iter()
                    .map(|c| ContactJson::new(&c.point, &c.normal, &hand.links[c.link].name))
                    .collect(),
                epsilon: g.epsilon,
                epsilon_upper: g.epsilon_upper,
                volume: g.volume,
                gravity: g.gravity.into(),
                forces: g.forces.clone(),
                resisted_force: g.resisted_force,
                resisted_torque: g.resisted_torque,
                planned_disturbance: g.planned_disturbance,
                torques: g.torques.clone(),
                theta_ref: g.theta_ref.clone(),
                stable_planes: g.stable_planes.clone(),
                regrasp_pairs: g.regrasp_pairs.clone(),
                bimanual_pairs: g.bimanual_pairs.clone(),
                rest: g.rest.map(|(plane, roll)| RestJson { plane, roll_deg: roll.to_degrees() }),
                validation: None,
            }
        })
        .collect();
    Report {
        object: object.to_string(),
        source: absolute(&model.source),
        units: model.units.name(),
        hands: hands.iter().map(|h| h.hand.name.clone()).collect(),
        hand_sources: hands.iter().map(|h| h.hand.name.clone()).collect(),
        candidates: r.candidates,
        force_closure: r.force_closure,
        seconds: r.seconds,
        threads: rayon::current_num_threads(),
        torque_radius: r.torque_radius,
        friction: r.friction.clone(),
        mass,
        material: model.material.clone(),
        gravity: opts.gravity.into(),
        seed: opts.seed,
        cancelled: r.cancelled,
        stats: StatsJson {
            per_candidate_ms: r.stats.per_candidate_ms,
            toc_queries: r.stats.toc_queries,
            ca_iterations_mean: r.stats.ca_iterations_mean,
            rejections: r.stats.rejections.clone(),
            first_grasp_seconds: r.stats.first_grasp_seconds,
            grasp_300_seconds: r.stats.grasp_300_seconds,
            superquadrics: r.stats.superquadrics,
            decomposition_seconds,
            per_plane: r.stats.per_rest.iter().map(RestStatsJson::from).collect(),
        },
        stable_planes: Vec::new(),
        grasps,
    }
}

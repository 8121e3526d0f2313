//! What a planner run records of its parameters, and the fingerprint that tells whether a
//! stored run is current: one definition for `plan --db` and the app, so a run saved from the
//! app and one made by the CLI with the same options, hands and annotations fingerprint alike.
//!
//! In: the planner options, the object's source hash and annotation JSON, the hands. Out: the
//! `params` JSON of a run (every planner option, and `fingerprint`).

use super::StoreError;
use super::codec;
use super::hands::hand_files;
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::planner::PlanOptions;

/// Every planner option that changes the grasps, as JSON.
pub fn run_params(opts: &PlanOptions) -> serde_json::Value {
    serde_json::json!({
        "candidates": opts.candidates, "preshapes": opts.preshapes, "rolls": opts.rolls,
        "standoff": opts.standoff, "max_grasps": opts.max_grasps, "min_epsilon": opts.min_epsilon,
        "friction": opts.friction, "default_material": opts.default_material, "cone_edges": opts.cone_edges,
        "mass": opts.mass, "gravity": [opts.gravity.x, opts.gravity.y, opts.gravity.z], "seed": opts.seed,
        "disturbance": opts.disturbance, "cone_margin": opts.cone_margin,
        "min_planned": opts.min_planned, "rank": opts.rank,
        "stable_planes": opts.stable_planes, "bimanual": opts.bimanual,
        "dedup": [opts.dedup.position, opts.dedup.angle, opts.dedup.dofs],
        "threshold": opts.sim.threshold,
    })
}

/// A hand's content hash (its files' relative paths and bytes), as the `hands` table keys it.
pub fn hand_hash(hand: &Hand) -> Result<String, StoreError> {
    let files = hand_files(hand)?;
    let parts: Vec<&[u8]> = files.iter().flat_map(|(p, b)| [p.as_bytes(), b.as_slice()]).collect();
    Ok(codec::hash(&parts))
}

/// `params` with its `fingerprint`: a hash of the object's source, the annotations planned
/// under, `params`, the hands' hashes and semgrasp's version.
pub fn stamp(
    mut params: serde_json::Value,
    source_hash: &str,
    constraints: &serde_json::Value,
    hand_hashes: &[String],
) -> serde_json::Value {
    let fingerprint = codec::hash(&[
        source_hash.as_bytes(),
        constraints.to_string().as_bytes(),
        params.to_string().as_bytes(),
        hand_hashes.join(",").as_bytes(),
        env!("CARGO_PKG_VERSION").as_bytes(),
    ]);
    params["fingerprint"] = fingerprint.into();
    params
}

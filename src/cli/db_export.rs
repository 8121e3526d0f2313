//! `db export`'s JSON: an object record (mesh, texture as base64, properties, superquadrics,
//! annotations, planes) with its current run and grasps (`docs/database.md`).
//!
//! In: an [`ObjectRecord`] and its stored run. Out: the JSON value `db export` prints.

use super::hand::matrix;
use semgrasp_core::semantics::annotation;
use semgrasp_core::semantics::json::ContactJson;
use semgrasp_store::{ObjectRecord, StoredGrasp};
use serde::Serialize;

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 with padding (RFC 4648).
pub fn base64(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(B64[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[derive(Serialize)]
struct TextureJson {
    name: String,
    base64: String,
}

#[derive(Serialize)]
struct GraspJson<'a> {
    rank: usize,
    hand: &'a str,
    hand_hash: &'a str,
    side: &'a str,
    half: Option<&'a str>,
    preshape: &'a str,
    palm_pose: [[f64; 4]; 4],
    start_palm_pose: [[f64; 4]; 4],
    start_dofs: &'a [f64],
    approach: [f64; 3],
    dofs: &'a [f64],
    theta_ref: &'a [f64],
    torques: &'a [f64],
    forces: &'a [[f64; 3]],
    contacts: Vec<ContactJson>,
    epsilon: f64,
    epsilon_upper: f64,
    volume: f64,
    stable_planes: &'a [usize],
    regrasp_pairs: &'a [[usize; 2]],
    plane_grips: &'a [semgrasp_core::grasp::planner::plane_grips::PlaneGrip],
}

fn grasp_json(g: &StoredGrasp) -> GraspJson<'_> {
    GraspJson {
        rank: g.rank,
        hand: &g.hand,
        hand_hash: &g.hand_hash,
        side: g.side.name(),
        half: g.half.map(|h| h.name()),
        preshape: &g.preshape,
        palm_pose: matrix(&g.palm_pose),
        start_palm_pose: matrix(&g.start_pose),
        start_dofs: &g.start_dofs,
        approach: g.approach.into(),
        dofs: &g.dofs,
        theta_ref: &g.theta_ref,
        torques: &g.torques,
        forces: &g.forces,
        contacts: g.contacts.iter().map(|c| ContactJson::new(&c.point, &c.normal, &c.link)).collect(),
        epsilon: g.epsilon,
        epsilon_upper: g.epsilon_upper,
        volume: g.volume,
        stable_planes: &g.stable_planes,
        regrasp_pairs: &g.regrasp_pairs,
        plane_grips: &g.plane_grips,
    }
}

/// The export JSON of an object record and its grasps.
pub(super) fn export(
    o: &ObjectRecord,
    grasps: Option<&(semgrasp_store::StoredRun, Vec<StoredGrasp>)>,
) -> anyhow::Result<serde_json::Value> {
    let m = &o.mesh;
    // The planes the grasps' `stable_planes` index: computed, edits in place, then new ones.
    let planes = o.stable_planes()?;
    Ok(serde_json::json!({
        "name": o.name,
        "source": o.source,
        "source_hash": o.source_hash,
        "units": o.units,
        "unit_source": o.unit_source,
        "mass": o.mass,
        "material": o.material,
        "created": o.created,
        "updated": o.updated,
        "mesh": {
            "positions": m.positions.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            "triangles": m.triangles,
            "uvs": m.uvs,
            "normals": m.normals,
        },
        "texture": o.texture.as_ref().map(|(n, b)| TextureJson { name: n.clone(), base64: base64(b) }),
        "properties": o.properties,
        "superquadrics": o.superquadrics,
        "annotations": annotation::to_json(&o.annotations)["primitives"],
        "manual_planes": annotation::file_to_json(&[], &o.manual_planes)
            .get("stable_planes")
            .cloned()
            .unwrap_or_else(|| serde_json::json!([])),
        "stable_planes": planes,
        "run": grasps.map(|(r, _)| serde_json::json!({
            "params": r.params, "seed": r.seed, "version": r.version, "constraints": r.constraints,
            "started": r.started, "seconds": r.seconds, "candidates": r.candidates,
            "force_closure": r.force_closure, "stats": r.stats,
        })),
        "grasps": grasps.map_or_else(Vec::new, |(_, g)| g.iter().map(grasp_json).collect::<Vec<_>>()),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}

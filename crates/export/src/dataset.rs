//! Grasp sets as the dexterous-grasp datasets store them: DexGraspNet's `.npy` (a list of
//! dicts, the hand root as `WRJT*` translations and `WRJR*` static-xyz Euler angles, joints by
//! name) and BODex's `.npz` (`robot_pose` per grasp and stage: pregrasp, grasp, squeeze, each
//! the root pose `x y z qw qx qy qz` and the joint values). The field mapping is in
//! `docs/formats.md`.
//!
//! In: the object's file and [`ExportGrasp`]s. Out: the file's bytes ([`super::npy`]).

use crate::npy::{self, Data, Value};
use crate::{ExportError, ExportGrasp, joint_values};
use nalgebra::Isometry3;

/// DexGraspNet's names of the root translation and rotation.
pub const ROOT_NAMES: [&str; 6] = ["WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz"];

/// A root pose and joint values as a DexGraspNet `qpos` dict.
fn qpos(g: &ExportGrasp<'_>, pose: &Isometry3<f64>, q: &[f64]) -> Value {
    let root = g.root_at(pose);
    let t = root.translation.vector;
    // Static x-y-z Euler angles: R = Rz(rz) Ry(ry) Rx(rx), transforms3d's `sxyz`.
    let (rx, ry, rz) = root.rotation.euler_angles();
    let mut items: Vec<(String, Value)> = ROOT_NAMES
        .iter()
        .zip([t.x, t.y, t.z, rx, ry, rz])
        .map(|(n, v)| (n.to_string(), Value::Float(v)))
        .collect();
    items.extend(joint_values(g.hand, q).into_iter().map(|(n, v)| (n, Value::Float(v))));
    Value::Dict(items)
}

/// The DexGraspNet `.npy` of `grasps` on the object `object` (scale 1: semgrasp's metres).
pub fn dexgraspnet(object: &str, grasps: &[ExportGrasp<'_>]) -> Result<Vec<u8>, ExportError> {
    let mut items = Vec::new();
    for g in grasps {
        g.check()?;
        items.push(Value::Dict(vec![
            ("object_code".into(), Value::Str(object.to_string())),
            ("hand".into(), Value::Str(g.hand.name.clone())),
            ("scale".into(), Value::Float(1.0)),
            ("qpos".into(), qpos(g, &g.palm_pose, g.dofs)),
            ("qpos_st".into(), qpos(g, &g.start_pose, g.start_dofs)),
            ("qpos_squeeze".into(), qpos(g, &g.palm_pose, g.theta_ref)),
        ]));
    }
    Ok(npy::objects(items))
}

/// The pose `x y z qw qx qy qz` of the root and the joint values.
fn stage(g: &ExportGrasp<'_>, pose: &Isometry3<f64>, q: &[f64]) -> Vec<f64> {
    let root = g.root_at(pose);
    let (t, r) = (root.translation.vector, root.rotation.quaternion());
    let mut v = vec![t.x, t.y, t.z, r.w, r.i, r.j, r.k];
    v.extend(joint_values(g.hand, q).into_iter().map(|(_, x)| x));
    v
}

/// The BODex-style `.npz` of `grasps` (one hand) on the object `object`.
pub fn bodex(object: &str, grasps: &[ExportGrasp<'_>]) -> Result<Vec<u8>, ExportError> {
    let Some(first) = grasps.first() else {
        return Err(ExportError::Input("no grasps to export".into()));
    };
    if let Some(g) = grasps.iter().find(|g| g.hand.name != first.hand.name) {
        return Err(ExportError::Unsupported(format!(
            "a BODex file holds one hand's grasps, but these are of {} and {}",
            first.hand.name, g.hand.name
        )));
    }
    let joints: Vec<String> = joint_values(first.hand, first.dofs).into_iter().map(|(n, _)| n).collect();
    let width = 7 + joints.len();
    let mut poses = Vec::with_capacity(grasps.len() * 3 * width);
    for g in grasps {
        g.check()?;
        poses.extend(stage(g, &g.start_pose, g.start_dofs));
        poses.extend(stage(g, &g.palm_pose, g.dofs));
        poses.extend(stage(g, &g.palm_pose, g.theta_ref));
    }
    let f = |v: Vec<f64>| Data::F64(v);
    let entries = vec![
        ("robot_pose.npy".to_string(), npy::array(&[grasps.len(), 3, width], &f(poses))?),
        ("joint_names.npy".into(), npy::array(&[joints.len()], &Data::Str(joints))?),
        ("hand.npy".into(), npy::array(&[1], &Data::Str(vec![first.hand.name.clone()]))?),
        ("obj_path.npy".into(), npy::array(&[1], &Data::Str(vec![object.to_string()]))?),
        ("obj_scale.npy".into(), npy::array(&[1], &f(vec![1.0]))?),
        ("obj_pose.npy".into(), npy::array(&[7], &f(vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))?),
    ];
    npy::npz(&entries)
}

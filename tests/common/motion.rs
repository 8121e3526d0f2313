//! A planned grasp's motion as JSON gives it (palm poses, DOFs), sampled by brute force:
//! included by the CLI tests with `#[path]`.
#![allow(
    dead_code,
    clippy::unwrap_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use serde_json::Value;

pub fn pose(v: &Value) -> Isometry3<f64> {
    let m: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    )
}

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// Brute force, independent of the query's shape casts and closing samples: the lowest world z
/// of the hand's hull vertices and of points spread over its hull edges, at the grasp, at 40
/// steps of the approach (preshape) and at 100 steps of the closing (palm at the grasp).
pub fn lowest(hand: &Hand, g: &Value) -> [f64; 3] {
    lowest_by(hand, g, |p| p.z)
}

/// [`lowest`] of any height function of the points (e.g. the distance above a tilted table).
pub fn lowest_by(hand: &Hand, g: &Value, height: impl Fn(&Point3<f64>) -> f64) -> [f64; 3] {
    let (palm, start) = (pose(&g["palm_pose"]), pose(&g["start_palm_pose"]));
    let (q, q0) = (floats(&g["dofs"]), floats(&g["start_dofs"]));
    let low = |palm: &Isometry3<f64>, q: &[f64]| {
        let root = palm * hand.palm.inverse();
        let poses = link_poses(hand, q);
        let mut z = f64::INFINITY;
        for (l, link) in hand.links.iter().enumerate() {
            for hull in &link.convex {
                for (i, a) in hull.iter().enumerate() {
                    let b = hull[(i * 7 + 3) % hull.len()];
                    for t in [0.0, 0.25, 0.5, 0.75] {
                        let p = Point3::from(a.coords * (1.0 - t) + b.coords * t);
                        z = z.min(height(&(root * (poses[l] * p))));
                    }
                }
            }
        }
        z
    };
    let approach = (0..=40)
        .map(|k| {
            let t = f64::from(k) / 40.0;
            let tr = start.translation.vector * (1.0 - t) + palm.translation.vector * t;
            low(&Isometry3::from_parts(Translation3::from(tr), palm.rotation), &q0)
        })
        .fold(f64::INFINITY, f64::min);
    let closing = (0..=100)
        .map(|k| {
            let t = f64::from(k) / 100.0;
            let qt: Vec<f64> = q0.iter().zip(&q).map(|(a, b)| a + (b - a) * t).collect();
            low(&palm, &qt)
        })
        .fold(f64::INFINITY, f64::min);
    [low(&palm, &q), approach, closing]
}

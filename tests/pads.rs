//! A gripper's pads conform to a scanned face: a box whose faces bulge like a scanned carton's
//! (0.4 mm at a face's centre, none at its edges, on a 1.25 mm mesh) squeezed by the Franka's
//! pads gives
//! each pad a patch over the overlap of its gripping face with the box face (the independent
//! fact: the two rectangles), where a rigid pad within the 0.1 mm threshold touches only the
//! highest bumps; and which links are pads.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::sim::{box_mesh, franka_inner_face};
use nalgebra::{Point3, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::sim::pad::PAD_COMPLIANCE;
use semgrasp_core::grasp::sim::{GraspStart, HandBody, ObjectShape, Scene, SimOptions, simulate};
use semgrasp_core::semantics::Mesh;
use std::collections::HashMap;

const TAU: f64 = 1e-4;
/// How far a face bulges at its centre (m).
const AMP: f64 = 4e-4;

/// `m` with every triangle split in four `times` times (edge midpoints shared).
fn subdivide(mut m: Mesh, times: usize) -> Mesh {
    for _ in 0..times {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut tris = Vec::with_capacity(m.triangles.len() * 4);
        for t in m.triangles.clone() {
            let mut half = |a: u32, b: u32| {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let p =
                        Point3::from((m.positions[a as usize].coords + m.positions[b as usize].coords) / 2.0);
                    m.positions.push(p);
                    (m.positions.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (half(t[0], t[1]), half(t[1], t[2]), half(t[2], t[0]));
            tris.extend([[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]);
        }
        m.triangles = tris;
    }
    m.uvs.clear();
    m.normals.clear();
    m
}

/// A box at `centre` with half extents `half` whose faces bulge: every vertex moved out along
/// its face's normal by [`AMP`]·(1 − u²)(1 − v²), (u, v) its place on the face scaled to ±1
/// (none on the edges, so the mesh stays closed).
fn scanned_box(centre: Point3<f64>, half: Vector3<f64>) -> Mesh {
    let mut m = subdivide(box_mesh(centre, half), 5);
    for p in &mut m.positions {
        let d = *p - centre;
        let on: Vec<usize> = (0..3).filter(|&k| (d[k].abs() - half[k]).abs() < 1e-12).collect();
        if let [k] = on[..] {
            let bulge: f64 = (0..3).filter(|&j| j != k).map(|j| 1.0 - (d[j] / half[j]).powi(2)).product();
            p[k] += d[k].signum() * AMP * bulge;
        }
    }
    m
}

#[test]
fn franka_pads_conform_to_a_scanned_face_over_their_overlap_with_it() {
    let hand = builtin::load("franka_hand", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let right = hand.link_index("panda_rightfinger").unwrap();
    let left = hand.link_index("panda_leftfinger").unwrap();
    let (_, (fx0, fx1), (fz0, fz1)) = franka_inner_face(&hand, &body);
    // 4 cm wide between the pads, narrower than the pad along x and longer along z: the
    // overlap is [box x] × [pad z].
    let half = Vector3::new(0.4 * (fx1 - fx0), 0.02, fz1 - fz0);
    let centre = Point3::new(0.5 * (fx0 + fx1), 0.003, 0.5 * (fz0 + fz1));
    let scene = Scene::new(ObjectShape::new(&scanned_box(centre, half)).unwrap());
    let start =
        GraspStart { palm_pose: hand.palm, dofs: vec![0.04], approach: None, spin: None, depth: None };
    let opts = SimOptions { approach_distance: Some(0.0), ..Default::default() };
    let g = simulate(&hand, &body, &scene, &start, &opts).unwrap();
    assert_eq!(g.failure, None);
    // The patch is sampled on a 9 × 9 grid over the pad's face: its outline lies within a
    // cell of the overlap's border.
    let cell = ((fx1 - fx0) / 9.0).max((fz1 - fz0) / 9.0);
    for (l, side) in [(left, 1.0), (right, -1.0)] {
        let on: Vec<_> = g.contacts.iter().filter(|c| c.link == l).collect();
        for c in &on {
            assert!(c.distance <= TAU + PAD_COMPLIANCE + 1e-9, "{}: gap {}", hand.links[l].name, c.distance);
            let face_y = centre.y + side * 0.02;
            assert!((c.point.y - face_y).abs() <= AMP + 1e-9, "off the face: {}", c.point);
        }
        let (x0, x1) = extent(on.iter().map(|c| c.point.x));
        let (z0, z1) = extent(on.iter().map(|c| c.point.z));
        let (bx0, bx1) = (centre.x - half.x, centre.x + half.x);
        let name = &hand.links[l].name;
        assert!(x0 - bx0 < cell && bx1 - x1 < cell, "{name}: x [{x0}, {x1}] vs the overlap's [{bx0}, {bx1}]");
        assert!(z0 - fz0 < cell && fz1 - z1 < cell, "{name}: z [{z0}, {z1}] vs the overlap's [{fz0}, {fz1}]");
        assert!(
            x0 >= bx0 - AMP && x1 <= bx1 + AMP && z0 >= fz0 - AMP && z1 <= fz1 + AMP,
            "{name}: outside: x [{x0}, {x1}] z [{z0}, {z1}] vs [{bx0}, {bx1}] [{fz0}, {fz1}]"
        );
    }
}

fn extent(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
}

/// Pads are the last links with pieces of a finger pair one closing DOF moves: the grippers'
/// fingertips and pads, and no link of a dexterous hand, whose fingers each have their own DOFs
/// (their contacts stay the rigid ones).
#[test]
fn the_pads_are_the_grippers_fingertips_and_no_dexterous_hand_has_any() {
    for (name, _) in builtin::builtin().unwrap() {
        let hand = builtin::load(&name, &Default::default()).unwrap();
        let body = HandBody::new(&hand).unwrap();
        let pads = body.pad_pair.map(|(_, p)| p.map(|l| hand.links[l].name.clone()));
        let want = match name.as_str() {
            "franka_hand" => Some(["panda_leftfinger".to_owned(), "panda_rightfinger".to_owned()]),
            "robotiq_2f85" => Some(["left_inner_finger_pad".to_owned(), "right_inner_finger_pad".to_owned()]),
            _ => None,
        };
        assert_eq!(pads, want, "{name}");
    }
}

//! The comparison baseline: the same time-of-contact queries answered by parry's nonlinear
//! shape cast.
//!
//! In: a [`Motion`], moving and fixed links, the [`Scene`]. Out: a [`Toc`]. parry's cast
//! moves one rigid body with a constant twist, so each moving link gets the twist it has at
//! the start of each motion segment (between DOF limit events), rotating about its first
//! moving joint's origin. That is exact for a link moved by one joint or by a rigid palm
//! translation, and an approximation for links further out; it is here to be timed against.

use super::body::HandBody;
use super::convert;
use super::motion::Motion;
use super::scene::Scene;
use super::toc::{Toc, Touch, Touched};
use crate::grasp::hand::Hand;
use nalgebra::Point3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{NonlinearRigidMotion, cast_shapes_nonlinear};
use parry3d_f64::shape::Shape;

/// First contact of the `moving` links along `motion`, by parry's nonlinear cast.
pub fn time_of_contact(
    hand: &Hand,
    body: &HandBody,
    scene: &Scene,
    motion: &Motion,
    moving: &[usize],
    fixed: &[usize],
) -> Toc {
    let mut toc = Toc::default();
    let (mut q, mut poses, mut rates) = (Vec::new(), Vec::new(), Vec::new());
    motion.poses_at(hand, 0.0, &mut q, &mut poses);
    let statics: Vec<(usize, Pose)> = fixed
        .iter()
        .flat_map(|&l| body.link_geoms[l].iter().map(move |&g| (g, l)))
        .map(|(g, l)| (g, convert::pose(&poses[l])))
        .collect();
    let mut s = 0.0;
    while s < motion.end {
        toc.iterations += 1;
        motion.poses_at(hand, s, &mut q, &mut poses);
        motion.rates_at(s, &mut rates);
        let seg = motion.next_event(s) - s;
        let mut best: Option<(f64, Touch)> = None;
        for &l in moving {
            let bound = motion.link_bound(hand, body, l, s, &poses, &rates);
            let center = body.reach[l]
                .iter()
                .find(|(j, _)| hand.joints[*j].coupling.terms.iter().any(|&(k, _)| rates[k] != 0.0))
                .map(|&(j, _)| {
                    let jt = &hand.joints[j];
                    Point3::from((poses[jt.parent] * jt.origin).translation.vector)
                })
                .or(motion.spin.map(|sp| sp.center + motion.velocity * s))
                .unwrap_or(bound.origin);
            let local = poses[l].inverse_transform_point(&center);
            let m = NonlinearRigidMotion::new(
                convert::pose(&poses[l]),
                convert::point(&local),
                convert::vec(&bound.velocity_at(&center)),
                convert::vec(&bound.omega),
            );
            for &g in &body.link_geoms[l] {
                let shape = &body.geoms[g].shape;
                let mut try_item = |pose: &Pose, item: &dyn Shape, what: Touched| {
                    toc.distance_queries += 1;
                    let other = NonlinearRigidMotion::constant_position(*pose);
                    if let Ok(Some(hit)) = cast_shapes_nonlinear(&m, shape, &other, item, 0.0, seg, true) {
                        let t = hit.time_of_impact;
                        if best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                            best = Some((t, Touch { link: l, what, distance: 0.0 }));
                        }
                    }
                };
                try_item(&Pose::IDENTITY, &scene.object.trimesh, Touched::Object(u32::MAX));
                for (i, ob) in scene.obstacles.iter().enumerate() {
                    try_item(&ob.pose, ob.shape.as_ref(), Touched::Obstacle(i));
                }
                for (og, op) in &statics {
                    let other = &body.geoms[*og];
                    if !body.ignored(l, other.link) {
                        try_item(op, &other.shape, Touched::Link(other.link));
                    }
                }
            }
        }
        if let Some((t, touch)) = best {
            toc.time = s + t;
            toc.touches.push(touch);
            return toc;
        }
        s += seg;
    }
    toc.time = motion.end;
    toc
}

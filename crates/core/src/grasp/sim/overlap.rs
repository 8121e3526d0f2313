//! Whether a hand placed at link poses overlaps the object: some link piece crosses its
//! surface or lies wholly inside it.
//!
//! In: the hand's body, the object's shape and the link poses (object frame). Out: yes or no,
//! and the distance queries it took. The start check of every candidate (`phases.rs`) and the
//! planner's check of a gripper straddling a pair (`planner::antipodal::straddle`) use it.

use super::body::HandBody;
use super::convert;
use super::object::ObjectShape;
use nalgebra::Isometry3;
use parry3d_f64::shape::Triangle;

/// Whether some piece of `body` at `poses` crosses the object's surface
/// ([`ObjectShape::overlaps`] culls with certified separating planes, parry's exact
/// intersection test decides each triangle left) or lies inside it (one hull vertex
/// suffices: a piece that does not cross the surface is wholly inside or outside). Adds the
/// distance queries to `queries`.
pub fn overlaps_at(
    body: &HandBody,
    object: &ObjectShape,
    poses: &[Isometry3<f64>],
    queries: &mut u32,
) -> bool {
    let mut world = Vec::new();
    let crosses = body.geoms.iter().any(|g| {
        let pose = &poses[g.link];
        world.clear();
        world.extend(g.placed(pose));
        let sphere = g.sphere_at(pose);
        let ppose = convert::pose(pose);
        let mut exact_queries = 0;
        let mut exact = |tri: &Triangle| {
            exact_queries += 1;
            parry3d_f64::query::intersection_test(&ppose, &g.shape, &parry3d_f64::math::Pose::IDENTITY, tri)
                .is_ok_and(|i| i.intersecting)
        };
        let hit = object.overlaps(&world, &sphere, &mut exact, queries);
        *queries += exact_queries;
        hit
    });
    crosses
        || body.geoms.iter().any(|g| g.points.first().is_some_and(|p| object.contains(&(poses[g.link] * p))))
}

//! What a shown grasp is drawn with besides its own hand: its bimanual partner (the other hand
//! of the pair, on the other half of the middle plane) and, for a grasp that is a regrasp
//! between the plane the object stands on and another, the object on that other plane beside
//! the first with the same hand, so the teacher sees both resting poses at once.
//!
//! In: the app state, the view being built, the shown grasp. Out: hands pushed into the view;
//! a second scene, moved beside the first, appended to the draw list.

use super::state::App;
use nalgebra::{Matrix4, Rotation3, Vector3};
use semgrasp_core::grasp::planner::PlannedGrasp;
use semgrasp_render::RenderScene;
use semgrasp_view::{GraspView, ObjectView, compose};

fn grasp_view<'a>(app: &'a App, i: usize, g: &'a PlannedGrasp) -> Option<GraspView<'a>> {
    let (h, m) = (app.hands().hands.get(g.hand)?, app.hands().meshes.get(g.hand)?);
    Some(GraspView {
        hand: &h.hand,
        meshes: m,
        palm_pose: g.palm_pose,
        dofs: &g.dofs,
        contacts: g.contacts.iter().map(|c| (c.point.coords.into(), c.normal.into())).collect(),
        index: i,
        selected: app.selected_grasp() == Some(i),
    })
}

/// Pushes grasp `i`'s hand and its first bimanual partner's (an index into the same list).
pub fn push_hands<'a>(app: &'a App, view: &mut ObjectView<'a>, i: usize, g: &'a PlannedGrasp) {
    view.grasps.extend(grasp_view(app, i, g));
    let grasps = &app.run().grasps;
    if let Some(&j) = g.bimanual_pairs.iter().find(|&&j| j != i && j < grasps.len()) {
        view.grasps.extend(grasp_view(app, j, &grasps[j]));
    }
}

/// The other plane of the shown grasp's first regrasp pair with the plane `stand`, if any.
pub fn regrasp_partner(g: &PlannedGrasp, stand: usize) -> Option<usize> {
    g.regrasp_pairs.iter().find_map(|&[a, b]| match (a == stand, b == stand) {
        (true, _) => Some(b),
        (_, true) => Some(a),
        _ => None,
    })
}

/// The transform taking the object resting on plane `(n_from, p_from)` to resting on
/// `(n_to, p_to)`, `offset` beyond it: its contact point goes to `p_to + offset`, its outward
/// normal to `n_to`.
pub fn rest_transform(
    n_from: Vector3<f64>,
    p_from: Vector3<f64>,
    n_to: Vector3<f64>,
    p_to: Vector3<f64>,
    offset: Vector3<f64>,
) -> Matrix4<f64> {
    let r = Rotation3::rotation_between(&n_from, &n_to).unwrap_or_else(|| {
        // Opposite normals: a half turn about any axis in the plane.
        let (u, _) = semgrasp_core::semantics::polygon::plane_basis(&n_to.normalize());
        Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(u), std::f64::consts::PI)
    });
    Matrix4::new_translation(&(p_to + offset)) * r.to_homogeneous() * Matrix4::new_translation(&-p_from)
}

/// With the object standing on a plane and the shown grasp a regrasp to another, appends the
/// object on that other plane (table, hand and all) beside the first, one object diagonal to
/// the camera's right. Returns the other plane.
pub fn add_regrasp_copy(app: &App, view: &ObjectView, scene: &mut RenderScene) -> Option<usize> {
    let stand = view.stable_plane?;
    let shown = view.grasps.first()?;
    let g = app.run().grasps.get(shown.index)?;
    let other = regrasp_partner(g, stand)?;
    let (from, to) = (view.stable_planes.get(other)?, view.stable_planes.get(stand)?);
    let camera = app.camera().camera(Some(to.normal));
    let right = (camera.target - camera.eye).cross(&camera.up).cast::<f64>();
    let n = to.normal.normalize();
    let right = (right - n * n.dot(&right)).try_normalize(1e-9)?;
    let offset = right * view.model.mesh.diagonal() * 1.2;
    let m = rest_transform(from.normal, from.point.coords, to.normal, to.point.coords, offset).cast::<f32>();
    let mut copy = ObjectView { stable_plane: Some(other), arrows: Vec::new(), ..view.clone() };
    copy.show.grid = false;
    copy.show.axes = false;
    let part = compose(&copy, app.assets());
    let at = |p: [f32; 3]| -> [f32; 3] { m.transform_point(&p.into()).into() };
    for mut i in part.instances {
        i.transform = m * i.transform;
        scene.instances.push(i);
    }
    for mut l in part.lines {
        (l.a, l.b) = (at(l.a), at(l.b));
        scene.lines.push(l);
    }
    Some(other)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rest_transform_puts_the_other_plane_down_at_the_offset() {
        let (n1, p1) = (Vector3::x(), Vector3::new(0.05, 0.0, 0.02));
        let (n0, p0) = (-Vector3::z(), Vector3::new(0.0, 0.0, -0.04));
        let off = Vector3::new(0.2, 0.0, 0.0);
        let m = rest_transform(n1, p1, n0, p0, off);
        let p = m.transform_point(&p1.into());
        assert!((p.coords - (p0 + off)).norm() < 1e-12);
        let tip = m.transform_point(&(p1 + n1).into());
        assert!((tip - p - n0).norm() < 1e-12, "the normal goes to the table's");
        // Opposite normals still give a proper rotation.
        let m =
            rest_transform(Vector3::z(), Vector3::zeros(), -Vector3::z(), Vector3::zeros(), Vector3::zeros());
        let tip = m.transform_point(&Vector3::z().into());
        assert!((tip.coords + Vector3::z()).norm() < 1e-12);
    }
}

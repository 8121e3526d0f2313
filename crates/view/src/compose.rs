//! One call that assembles a whole view of an object: the object, the overlays `Show` asks
//! for, hands at their grasps, and a camera framing it all.
//!
//! In: [`ObjectView`] (borrowed object data, prepared meshes, grasps to show). Out: the
//! [`RenderScene`] and, from [`frame`], a [`Camera`] for a preset view.

use super::{
    Arrow, Assets, HandMeshes, Patches, PickTarget, PlaneLabel, Show, add_approach_arrows, add_axes,
    add_contacts, add_grid, add_grid_in_plane, add_hand, add_middle_planes, add_object, add_primitives,
    add_stable_planes, add_superquadrics, palette,
};
use nalgebra::{Isometry3, Point3};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::superquadric::Superquadric;
use semgrasp_core::semantics::ObjectModel;
use semgrasp_core::semantics::annotation::Annotation;
use semgrasp_core::semantics::stable::StablePlane;
use semgrasp_render::{Camera, MeshData, RenderScene, TextureData, View};
use std::sync::Arc;

/// A hand at a grasp.
#[derive(Debug, Clone)]
pub struct GraspView<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// Its tessellated links.
    pub meshes: &'a HandMeshes,
    /// Palm pose (object frame).
    pub palm_pose: Isometry3<f64>,
    /// DOF values.
    pub dofs: &'a [f64],
    /// Contacts: point and normal (into the object).
    pub contacts: Vec<([f64; 3], [f64; 3])>,
    /// Its index in the grasp list (its pick ID).
    pub index: usize,
    /// Drawn in the selection colour.
    pub selected: bool,
}

/// Everything to draw for one object.
#[derive(Debug, Clone)]
pub struct ObjectView<'a> {
    /// The object.
    pub model: &'a ObjectModel,
    /// Its render mesh ([`super::object_mesh`]).
    pub mesh: &'a Arc<MeshData>,
    /// Its texture.
    pub texture: Option<&'a Arc<TextureData>>,
    /// The teacher's primitives.
    pub annotations: &'a [Annotation],
    /// Superquadric parts.
    pub superquadrics: &'a [Superquadric],
    /// Hands at grasps.
    pub grasps: Vec<GraspView<'a>>,
    /// The friction coefficient the cones are drawn with.
    pub friction: f64,
    /// The stable planes (the object's computed ones, or with the teacher's edits and additions).
    pub stable_planes: &'a [StablePlane],
    /// The plane the object stands on: drawn as a table (the others as contact patches).
    pub stable_plane: Option<usize>,
    /// Their contact patches made once (None, or patches of other planes: made here).
    pub patches: Option<&'a Patches>,
    /// The middle planes (the bounding box's, or moved by the teacher).
    pub middle_planes: &'a [semgrasp_core::semantics::obb::Plane],
    /// Approach arrows of the grasps shown.
    pub arrows: Vec<Arrow>,
    /// The selected primitive.
    pub selected_primitive: Option<usize>,
    /// Overlays.
    pub show: Show,
}

/// Builds the draw list, ground grid and axes included when shown.
pub fn compose(view: &ObjectView, assets: &Assets) -> RenderScene {
    compose_labelled(view, assets).0
}

/// [`compose`], with the stable planes' labels for the caller to write.
pub fn compose_labelled(view: &ObjectView, assets: &Assets) -> (RenderScene, Vec<PlaneLabel>) {
    let mut scene = RenderScene::default();
    let mut labels = Vec::new();
    add_object(&mut scene, view.mesh, view.texture);
    let show = &view.show;
    if show.primitives {
        add_primitives(&mut scene, assets, view.annotations, view.selected_primitive);
    }
    let diagonal = view.model.mesh.diagonal();
    if show.stable_planes {
        let made;
        let patches = match view.patches {
            Some(p) if p.is_for(view.stable_planes) => p,
            _ => {
                made = Patches::new(&view.model.properties.hull.vertices, diagonal, view.stable_planes);
                &made
            }
        };
        labels = add_stable_planes(&mut scene, assets, patches, diagonal, view.stable_plane);
    }
    if show.approaches {
        add_approach_arrows(&mut scene, &view.arrows, diagonal * 0.2);
    }
    if show.middle_planes {
        add_middle_planes(&mut scene, assets, view.model, view.middle_planes);
    }
    if show.superquadrics {
        add_superquadrics(&mut scene, view.superquadrics, 8);
    }
    let size = (view.model.mesh.diagonal() as f32 * 0.08).clamp(0.004, 0.02);
    for g in view.grasps.iter().filter(|_| show.hands) {
        let colour = if g.selected { palette::hand_selected() } else { palette::hand() };
        add_hand(&mut scene, g.meshes, g.hand, &g.palm_pose, g.dofs, colour, PickTarget::Grasp(g.index).id());
        add_contacts(&mut scene, assets, &g.contacts, view.friction, size, show);
    }
    if let Some((lo, hi)) = view.model.mesh.bounds() {
        let diag = (hi - lo).norm() as f32;
        let standing = view.stable_plane.and_then(|k| view.stable_planes.get(k));
        if show.grid {
            let step = 10f32.powf((diag / 8.0).log10().round());
            match standing {
                // Standing on a plane: the grid lies on its table, under the object.
                Some(p) => {
                    let n = p.normal.normalize();
                    let (u, v) = semgrasp_core::semantics::polygon::plane_basis(&n);
                    let c = (p.point.coords + n * diagonal * 3e-3).cast::<f32>();
                    add_grid_in_plane(&mut scene, c, u.cast(), v.cast(), diag, step);
                }
                None => add_grid(
                    &mut scene,
                    [((lo.x + hi.x) * 0.5) as f32, ((lo.y + hi.y) * 0.5) as f32],
                    lo.z as f32,
                    diag,
                    step,
                ),
            }
        }
        if show.axes {
            add_axes(&mut scene, diag * 0.3);
        }
    }
    (scene, labels)
}

/// A camera for `view` framing the object and every hand (not the grid).
pub fn frame(view: &ObjectView, assets: &Assets, preset: View, aspect: f32) -> Camera {
    let mut core = ObjectView {
        show: Show { grid: false, axes: false, ..view.show },
        arrows: Vec::new(),
        ..view.clone()
    };
    core.show.stable_planes = false;
    core.show.middle_planes = false;
    let scene = compose(&core, assets);
    let (lo, hi) =
        scene.bounds().unwrap_or((Point3::new(-0.05, -0.05, -0.05), Point3::new(0.05, 0.05, 0.05)));
    Camera::framing(lo, hi, preset, aspect)
}

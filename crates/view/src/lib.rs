//! semgrasp-view: building the renderer's draw list from semgrasp's data: what is shown, in which colours, and
//! under which pick IDs.
//!
//! In: an [`ObjectModel`](semgrasp_core::semantics::ObjectModel), annotations, superquadric parts,
//! hands with poses and DOFs, contacts. Out: instances and lines appended to a
//! [`RenderScene`](semgrasp_render::RenderScene), and [`PickTarget`] to decode the renderer's
//! pick IDs. Meshes are made once in [`Assets`] and shared by `Arc`, so rebuilding the scene
//! every frame re-uploads nothing.

mod approach;
mod compose;
mod hand;
mod object;
mod overlays;
mod primitives;
mod stable;

pub use approach::{Arrow, add_approach_arrows};
pub use compose::{GraspView, ObjectView, compose, compose_labelled, frame};
pub use hand::{HandMeshes, add_contacts, add_hand};
pub use object::{add_middle_planes, add_object, add_plane_quad, mesh_data, object_mesh, object_texture};
pub use overlays::{add_axes, add_grid, add_grid_in_plane, add_superquadrics};
pub use primitives::add_primitives;
pub use stable::{Patches, PlaneLabel, add_stable_planes, contact_patch};

use semgrasp_render::{MeshData, shapes};
use std::sync::Arc;

/// The colours (linear RGBA, from the sRGB values in the comments).
pub mod palette {
    use semgrasp_render::srgb;

    /// Obstacle primitives: sRGB (230, 60, 50), alpha 0.4.
    pub fn obstacle() -> [f32; 4] {
        srgb(230, 60, 50, 0.4)
    }
    /// Must-touch primitives: sRGB (40, 180, 90), alpha 0.4.
    pub fn must_touch() -> [f32; 4] {
        srgb(40, 180, 90, 0.4)
    }
    /// Stable planes' contact patches: sRGB (70, 130, 230), alpha 0.45.
    pub fn stable_plane() -> [f32; 4] {
        srgb(70, 130, 230, 0.45)
    }
    /// The table under the plane the object stands on: sRGB (185, 160, 120), alpha 0.55.
    pub fn table() -> [f32; 4] {
        srgb(185, 160, 120, 0.55)
    }
    /// The quality scale of approach arrows, `t` in [0, 1]: red (worst shown) through amber to
    /// green (best), linearly between sRGB (215, 50, 40), (240, 190, 30), (30, 160, 70).
    pub fn quality(t: f64) -> [f32; 4] {
        let [r, g, b] = quality_srgb(t);
        srgb(r, g, b, 1.0)
    }
    /// [`quality`] as sRGB bytes (for a legend drawn by the UI).
    pub fn quality_srgb(t: f64) -> [u8; 3] {
        let t = t.clamp(0.0, 1.0);
        let (a, b, s) = if t < 0.5 {
            ([215.0, 50.0, 40.0], [240.0, 190.0, 30.0], t * 2.0)
        } else {
            ([240.0, 190.0, 30.0], [30.0, 160.0, 70.0], t * 2.0 - 1.0)
        };
        let c = |k: usize| (a[k] + (b[k] - a[k]) * s).round() as u8;
        [c(0), c(1), c(2)]
    }
    /// Middle planes 0, 1, 2: amber, violet, teal, alpha 0.3.
    pub fn middle_plane(i: usize) -> [f32; 4] {
        [srgb(240, 170, 40, 0.3), srgb(190, 90, 220, 0.3), srgb(40, 190, 200, 0.3)][i % 3]
    }
    /// Hands: sRGB (165, 170, 180).
    pub fn hand() -> [f32; 4] {
        srgb(165, 170, 180, 1.0)
    }
    /// The selected hand: sRGB (120, 150, 220).
    pub fn hand_selected() -> [f32; 4] {
        srgb(120, 150, 220, 1.0)
    }
    /// Contact points: sRGB (255, 200, 0).
    pub fn contact() -> [f32; 4] {
        srgb(255, 200, 0, 1.0)
    }
    /// Contact normals: sRGB (255, 120, 0).
    pub fn normal() -> [f32; 4] {
        srgb(255, 120, 0, 1.0)
    }
    /// Friction cones: sRGB (255, 220, 80), alpha 0.35.
    pub fn cone() -> [f32; 4] {
        srgb(255, 220, 80, 0.35)
    }
    /// Superquadric wireframes: sRGB (30, 90, 200).
    pub fn superquadric() -> [f32; 4] {
        srgb(30, 90, 200, 1.0)
    }
    /// An untextured object: sRGB (200, 200, 200).
    pub fn object() -> [f32; 4] {
        srgb(200, 200, 200, 1.0)
    }
}

/// What a pick ID refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PickTarget {
    /// The object's surface.
    Object,
    /// Annotation `i`.
    Primitive(usize),
    /// Grasp `i` (its hand).
    Grasp(usize),
    /// Stable plane `i`.
    StablePlane(usize),
    /// Middle plane `i`.
    MiddlePlane(usize),
}

const KIND_SHIFT: u32 = 24;

impl PickTarget {
    /// The pick ID (kind in the top byte, index below; 0 is never used).
    pub fn id(self) -> u32 {
        let (kind, i) = match self {
            PickTarget::Object => (1, 0),
            PickTarget::Primitive(i) => (2, i),
            PickTarget::Grasp(i) => (3, i),
            PickTarget::StablePlane(i) => (4, i),
            PickTarget::MiddlePlane(i) => (5, i),
        };
        (kind << KIND_SHIFT) | (i as u32 & ((1 << KIND_SHIFT) - 1))
    }

    /// Decodes a pick ID.
    pub fn from_id(id: u32) -> Option<PickTarget> {
        let i = (id & ((1 << KIND_SHIFT) - 1)) as usize;
        match id >> KIND_SHIFT {
            1 => Some(PickTarget::Object),
            2 => Some(PickTarget::Primitive(i)),
            3 => Some(PickTarget::Grasp(i)),
            4 => Some(PickTarget::StablePlane(i)),
            5 => Some(PickTarget::MiddlePlane(i)),
            _ => None,
        }
    }
}

/// Which overlays to draw (`--show`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Show {
    /// Stable planes.
    pub stable_planes: bool,
    /// Middle planes.
    pub middle_planes: bool,
    /// Annotation primitives.
    pub primitives: bool,
    /// Superquadric wireframes.
    pub superquadrics: bool,
    /// Contact points and normals.
    pub contacts: bool,
    /// Friction cones.
    pub cones: bool,
    /// Approach arrows of the best grasps.
    pub approaches: bool,
    /// Hands at their grasps (on unless the viewer hides them to see the object; `--show`
    /// lists do not turn them off).
    pub hands: bool,
    /// The ground grid.
    pub grid: bool,
    /// The frame axes.
    pub axes: bool,
}

impl Default for Show {
    fn default() -> Self {
        Show {
            stable_planes: false,
            middle_planes: false,
            primitives: true,
            superquadrics: false,
            contacts: true,
            cones: false,
            approaches: true,
            hands: true,
            grid: true,
            axes: true,
        }
    }
}

impl Show {
    /// Nothing but what is drawn unconditionally (object, hands).
    pub fn none() -> Show {
        Show {
            stable_planes: false,
            middle_planes: false,
            primitives: false,
            superquadrics: false,
            contacts: false,
            cones: false,
            approaches: false,
            hands: true,
            grid: false,
            axes: false,
        }
    }

    /// Parses a comma-separated list of `stable-planes`, `middle-planes`, `primitives`,
    /// `superquadrics`, `contacts`, `cones`, `approaches`, `grid`, `axes` (only those are shown).
    pub fn parse(list: &str) -> Result<Show, String> {
        let mut s = Show::none();
        for item in list.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            match item {
                "stable-planes" => s.stable_planes = true,
                "middle-planes" => s.middle_planes = true,
                "primitives" => s.primitives = true,
                "superquadrics" => s.superquadrics = true,
                "contacts" => s.contacts = true,
                "cones" => s.cones = true,
                "approaches" => s.approaches = true,
                "grid" => s.grid = true,
                "axes" => s.axes = true,
                other => {
                    return Err(format!(
                        "unknown overlay '{other}' (known: stable-planes, middle-planes, primitives, \
                         superquadrics, contacts, cones, approaches, grid, axes)"
                    ));
                }
            }
        }
        Ok(s)
    }
}

/// Shared unit shapes (scaled by the instance transform) and a quad.
#[derive(Debug, Clone)]
pub struct Assets {
    /// A cube of half extent 1.
    pub cube: Arc<MeshData>,
    /// A sphere of radius 1.
    pub sphere: Arc<MeshData>,
    /// A cylinder of radius 1, half height 1.
    pub cylinder: Arc<MeshData>,
    /// A cone of radius 1, half height 1.
    pub cone: Arc<MeshData>,
    /// A two-sided square of half size 1.
    pub quad: Arc<MeshData>,
    /// A coarse sphere of radius 1 for contact markers (hundreds of them per view: software
    /// rasterisers pay per vertex).
    pub marker: Arc<MeshData>,
    /// A coarse cone of radius 1, half height 1, for friction cones.
    pub marker_cone: Arc<MeshData>,
}

impl Default for Assets {
    fn default() -> Self {
        Assets {
            cube: Arc::new(shapes::cuboid([1.0; 3])),
            sphere: Arc::new(shapes::sphere(1.0, 48)),
            cylinder: Arc::new(shapes::cylinder(1.0, 1.0, 48)),
            cone: Arc::new(shapes::cone(1.0, 1.0, 48)),
            quad: Arc::new(shapes::quad(1.0, 1.0)),
            marker: Arc::new(shapes::sphere(1.0, 10)),
            marker_cone: Arc::new(shapes::cone(1.0, 1.0, 16)),
        }
    }
}

/// An isometry in f64 as a 4×4 f32 matrix.
pub fn matrix(p: &nalgebra::Isometry3<f64>) -> nalgebra::Matrix4<f32> {
    p.to_homogeneous().cast::<f32>()
}

/// A dark, opaque outline colour of the same hue.
pub fn outline_of(c: [f32; 4]) -> [f32; 4] {
    [c[0] * 0.45, c[1] * 0.45, c[2] * 0.45, 1.0]
}

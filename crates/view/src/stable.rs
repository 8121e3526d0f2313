//! Stable planes drawn so the object stays visible: the plane the object stands on as a table
//! patch under it, every other plane as a small outlined patch where it touches the hull,
//! labelled with its index and resting probability.
//!
//! In: the object's hull and the stable planes to draw (the effective list: computed, edited,
//! added by hand). Out: instances and outline lines in the draw list, each patch under its
//! plane's pick ID, and [`PlaneLabel`]s for the caller to write (the renderer draws no text).

use super::{Assets, PickTarget, outline_of, palette};
use nalgebra::{Matrix4, Point2, Point3, Vector3};
use semgrasp_core::semantics::polygon::{convex_hull_2d, plane_basis};
use semgrasp_core::semantics::stable::StablePlane;
use semgrasp_render::{Instance, MeshData, RenderScene, Shading};
use std::sync::Arc;

/// A plane's label: where to write it (world) and what.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneLabel {
    /// The plane's index.
    pub index: usize,
    /// The patch's centre.
    pub at: [f32; 3],
    /// `k: p = 0.41`.
    pub text: String,
    /// The plane's probability (labels that collide give way to the more probable).
    pub probability: f64,
}

/// Where plane `p` touches `hull` (vertices within `tol` of it), as a convex polygon in the plane
/// (counter-clockwise about the normal), shrunk about its centroid to reach at most
/// `max_radius` from it (a small patch, not a face-sized fog); a disc of radius `min_radius`
/// about the plane's point where the contact is a point, an edge or a sliver (a rolling family,
/// a sphere).
pub fn contact_patch(
    p: &StablePlane,
    hull: &[Point3<f64>],
    tol: f64,
    min_radius: f64,
    max_radius: f64,
) -> Vec<Point3<f64>> {
    let n = p.normal.normalize();
    let (u, v) = plane_basis(&n);
    let d = n.dot(&p.point.coords);
    let touching: Vec<Point2<f64>> = hull
        .iter()
        .filter(|q| (n.dot(&q.coords) - d).abs() <= tol)
        .map(|q| Point2::new(u.dot(&(q - p.point)), v.dot(&(q - p.point))))
        .collect();
    let ring = convex_hull_2d(&touching);
    let poly: Vec<Point2<f64>> = ring.iter().map(|&i| touching[i]).collect();
    let area =
        poly.iter().zip(poly.iter().cycle().skip(1)).map(|(a, b)| a.x * b.y - a.y * b.x).sum::<f64>() * 0.5;
    let poly: Vec<Point2<f64>> = if poly.len() < 3 || area < (min_radius * min_radius) {
        (0..24)
            .map(|k| {
                let t = std::f64::consts::TAU * f64::from(k) / 24.0;
                Point2::new(min_radius * t.cos(), min_radius * t.sin())
            })
            .collect()
    } else {
        let c = poly.iter().fold(nalgebra::Vector2::zeros(), |s, q| s + q.coords) / poly.len() as f64;
        let reach = poly.iter().map(|q| (q.coords - c).norm()).fold(0.0, f64::max);
        let k = if reach > max_radius { max_radius / reach } else { 1.0 };
        poly.iter().map(|q| Point2::from(c + (q.coords - c) * k)).collect()
    };
    // Lifted a hair off the hull towards the table so the patch is not hidden in the surface.
    let lift = n * tol.max(1e-4);
    poly.iter().map(|q| p.point + u * q.x + v * q.y + lift).collect()
}

fn fan_mesh(ring: &[Point3<f64>], n: &Vector3<f64>) -> MeshData {
    let c = ring.iter().fold(Vector3::zeros(), |s, q| s + q.coords) / ring.len().max(1) as f64;
    let mut positions = vec![[c.x as f32, c.y as f32, c.z as f32]];
    positions.extend(ring.iter().map(|q| [q.x as f32, q.y as f32, q.z as f32]));
    let k = ring.len() as u32;
    let mut indices = Vec::with_capacity(6 * ring.len());
    for i in 0..k {
        let (a, b) = (1 + i, 1 + (i + 1) % k);
        // Both windings: the patch is seen from inside the object's side and from the table's.
        indices.extend([0, a, b, 0, b, a]);
    }
    let normal = [n.x as f32, n.y as f32, n.z as f32];
    MeshData { normals: vec![normal; positions.len()], positions, uvs: Vec::new(), indices }
}

/// The table under the plane the object stands on: a square of half size `half` about the
/// plane's point, lifted off by a hair, drawn translucent with an opaque border.
fn add_table(scene: &mut RenderScene, assets: &Assets, p: &StablePlane, half: f32, pick: u32) {
    let n = p.normal.normalize().cast::<f32>();
    let c = p.point.coords.cast::<f32>() + n * half * 2e-3;
    let (u, _) = plane_basis(&p.normal.normalize());
    let transform = super::object::plane_transform(c.into(), n, u.cast(), [half, half]);
    scene.instances.push(Instance {
        mesh: assets.quad.clone(),
        transform,
        colour: palette::table(),
        texture: None,
        shading: Shading::Unlit,
        pick,
    });
    let corner = |a: f32, b: f32| -> [f32; 3] { transform.transform_point(&Point3::new(a, b, 0.0)).into() };
    let ring = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
    scene.polyline(&ring, outline_of(palette::table()), true);
}

/// One plane's contact patch, ready to draw.
#[derive(Debug, Clone)]
struct Patch {
    mesh: Arc<MeshData>,
    outline: Vec<[f32; 3]>,
    label_at: [f32; 3],
}

/// The contact patches of a list of stable planes, made once: their meshes are shared by `Arc`,
/// so a scene rebuilt every frame from them re-uploads nothing (the app keeps one per plane
/// list; [`super::compose`] makes its own when given none, or one for other planes).
#[derive(Debug, Clone)]
pub struct Patches {
    planes: Vec<StablePlane>,
    items: Vec<Patch>,
}

impl Patches {
    /// The patches of `planes` on `hull` for an object of size `diagonal`.
    pub fn new(hull: &[Point3<f64>], diagonal: f64, planes: &[StablePlane]) -> Patches {
        let tol = (diagonal * 2e-3).max(5e-4);
        let items = planes
            .iter()
            .map(|p| {
                let ring = contact_patch(p, hull, tol, diagonal * 0.04, diagonal / 8.0);
                let n = p.normal.normalize();
                let c = ring.iter().fold(Vector3::zeros(), |s, q| s + q.coords) / ring.len().max(1) as f64;
                Patch {
                    mesh: Arc::new(fan_mesh(&ring, &n)),
                    outline: ring.iter().map(|q| [q.x as f32, q.y as f32, q.z as f32]).collect(),
                    label_at: (c + n * diagonal * 0.03).cast::<f32>().into(),
                }
            })
            .collect();
        Patches { planes: planes.to_vec(), items }
    }

    /// Whether these are the patches of `planes`.
    pub fn is_for(&self, planes: &[StablePlane]) -> bool {
        self.planes == planes
    }
}

/// Adds the stable planes of `patches`: `selected` as a table, the others as contact patches.
/// Returns their labels.
pub fn add_stable_planes(
    scene: &mut RenderScene,
    assets: &Assets,
    patches: &Patches,
    diagonal: f64,
    selected: Option<usize>,
) -> Vec<PlaneLabel> {
    let mut labels = Vec::new();
    for (k, (p, patch)) in patches.planes.iter().zip(&patches.items).enumerate() {
        let pick = PickTarget::StablePlane(k).id();
        let label = if p.probability >= 0.005 {
            format!("{k}: p = {:.2}", p.probability)
        } else {
            format!("{k}: p < 0.01")
        };
        if selected == Some(k) {
            let half = diagonal * 0.75;
            add_table(scene, assets, p, half as f32, pick);
            // Labelled near a corner of the table, where the object does not hide it.
            let (u, v) = plane_basis(&p.normal.normalize());
            let at = (p.point.coords + (u + v) * half * 0.6).cast::<f32>().into();
            labels.push(PlaneLabel { index: k, at, text: label, probability: f64::INFINITY });
            continue;
        }
        scene.instances.push(Instance {
            mesh: patch.mesh.clone(),
            transform: Matrix4::identity(),
            colour: palette::stable_plane(),
            texture: None,
            shading: Shading::Unlit,
            pick,
        });
        scene.polyline(&patch.outline, outline_of(palette::stable_plane()), true);
        labels.push(PlaneLabel { index: k, at: patch.label_at, text: label, probability: p.probability });
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;
    use semgrasp_core::semantics::stable::PlaneKind;

    fn plane(n: Vector3<f64>, p: Point3<f64>) -> StablePlane {
        StablePlane {
            kind: PlaneKind::Facet,
            normal: n,
            point: p,
            probability: 0.5,
            margin: 0.0,
            axis: None,
            members: 1,
            first_triangle: 0,
        }
    }

    #[test]
    fn a_cube_face_patch_is_the_face_and_a_corner_plane_gets_a_disc() {
        let hull: Vec<Point3<f64>> = (0..8)
            .map(|k| Point3::new(f64::from(k & 1), f64::from((k >> 1) & 1), f64::from((k >> 2) & 1)))
            .collect();
        let bottom = plane(-Vector3::z(), Point3::new(0.5, 0.5, 0.0));
        let ring = contact_patch(&bottom, &hull, 1e-3, 0.05, 1.0);
        assert_eq!(ring.len(), 4);
        for q in &ring {
            assert!((q.x - 0.5).abs() > 0.499 && (q.y - 0.5).abs() > 0.499, "{q}: a face corner");
            assert!((q.z + 1e-3).abs() < 1e-12, "lifted towards the table");
        }
        // Capped: the corners pulled in to 0.2 from the face's centre.
        for q in contact_patch(&bottom, &hull, 1e-3, 0.05, 0.2) {
            assert!(((q.xy() - nalgebra::Point2::new(0.5, 0.5)).norm() - 0.2).abs() < 1e-12, "{q}");
        }
        let s3 = 3f64.sqrt();
        let corner = plane(Vector3::new(1.0, 1.0, 1.0) / s3, Point3::new(1.0, 1.0, 1.0));
        let disc = contact_patch(&corner, &hull, 1e-3, 0.05, 1.0);
        assert_eq!(disc.len(), 24);
        for q in &disc {
            assert!(((q - Point3::new(1.0, 1.0, 1.0)).norm() - (0.05f64.powi(2) + 1e-6).sqrt()).abs() < 1e-9);
        }
    }

    #[test]
    fn the_selected_plane_is_a_table_and_the_others_patches_with_labels() {
        let hull: Vec<Point3<f64>> = (0..8)
            .map(|k| Point3::new(f64::from(k & 1), f64::from((k >> 1) & 1), f64::from((k >> 2) & 1)))
            .collect();
        let planes = [
            plane(-Vector3::z(), Point3::new(0.5, 0.5, 0.0)),
            plane(Vector3::x(), Point3::new(1.0, 0.5, 0.5)),
        ];
        let assets = Assets::default();
        let mut scene = RenderScene::default();
        let patches = Patches::new(&hull, 3f64.sqrt(), &planes);
        let labels = add_stable_planes(&mut scene, &assets, &patches, 3f64.sqrt(), Some(0));
        assert_eq!(
            labels.iter().map(|l| l.text.as_str()).collect::<Vec<_>>(),
            ["0: p = 0.50", "1: p = 0.50"]
        );
        assert_eq!(scene.instances.len(), 2);
        assert!(Arc::ptr_eq(&scene.instances[0].mesh, &assets.quad), "the table is the shared quad");
        assert_eq!(scene.instances[1].mesh.positions.len(), 5, "the face patch: centre + 4 corners");
        assert_eq!(scene.instances[1].pick, PickTarget::StablePlane(1).id());
        // Drawn again from the same patches: the same mesh, nothing new to upload.
        let mut again = RenderScene::default();
        add_stable_planes(&mut again, &assets, &patches, 3f64.sqrt(), Some(0));
        assert!(Arc::ptr_eq(&again.instances[1].mesh, &scene.instances[1].mesh));
    }
}

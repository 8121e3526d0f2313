//! A perspective camera: view and projection matrices (wgpu clip space, depth 0..1), preset
//! views that frame given bounds, projection of points to pixels and pixel rays.
//!
//! In: eye, target, up, vertical field of view, clip distances. Out: matrices and pixel maths
//! that the renderer, the picking and the tests share. Pixel (0, 0) is the top-left corner of
//! the image; pixel centres are at half-integers.

use nalgebra::{Matrix4, Point3, Vector3, Vector4};

/// A preset direction to look from (object frame, z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// From (+x, −y, +z), up z.
    Iso,
    /// From −y, up z.
    Front,
    /// From +x, up z.
    Side,
    /// From +z, up +y.
    Top,
}

impl View {
    /// Parses `iso`, `front`, `side` or `top`.
    pub fn parse(s: &str) -> Option<View> {
        match s {
            "iso" => Some(View::Iso),
            "front" => Some(View::Front),
            "side" => Some(View::Side),
            "top" => Some(View::Top),
            _ => None,
        }
    }

    /// Unit direction from the target to the eye, and the up vector.
    pub fn direction(self) -> (Vector3<f32>, Vector3<f32>) {
        match self {
            View::Iso => (Vector3::new(1.0, -1.0, 0.8).normalize(), Vector3::z()),
            View::Front => (-Vector3::y(), Vector3::z()),
            View::Side => (Vector3::x(), Vector3::z()),
            View::Top => (Vector3::z(), Vector3::y()),
        }
    }
}

/// A perspective camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position (world).
    pub eye: Point3<f32>,
    /// The point looked at.
    pub target: Point3<f32>,
    /// Up direction (not parallel to the view direction).
    pub up: Vector3<f32>,
    /// Vertical field of view (rad).
    pub fov_y: f32,
    /// Near clip distance (> 0).
    pub near: f32,
    /// Far clip distance.
    pub far: f32,
}

impl Camera {
    /// A camera looking from `view` at the box `lo..hi` from as close as puts all its corners
    /// inside the middle 90 % of an image of the given aspect (width / height).
    pub fn framing(lo: Point3<f32>, hi: Point3<f32>, view: View, aspect: f32) -> Camera {
        let fov_y = 35f32.to_radians();
        let center = nalgebra::center(&lo, &hi);
        let radius = ((hi - lo).norm() * 0.5).max(1e-4);
        let (dir, up) = view.direction();
        let corners: Vec<Point3<f32>> = (0..8)
            .map(|k| {
                Point3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        let at = |distance: f32| Camera {
            eye: center + dir * distance,
            target: center,
            up,
            fov_y,
            near: (distance - 2.0 * radius).max(distance * 0.01),
            far: distance + 4.0 * radius,
        };
        // The bounding sphere always fits at `far`; bisect down to the nearest distance where
        // every corner still projects inside the margin.
        let half_fov = (fov_y * 0.5).min(((fov_y * 0.5).tan() * aspect).atan());
        let (mut near, mut far) = (radius * 1.01, 1.1 * radius / half_fov.sin());
        let fits = |d: f32| {
            let c = at(d);
            let m = c.view_proj(aspect);
            corners.iter().all(|p| {
                let q = m * Vector4::new(p.x, p.y, p.z, 1.0);
                q.w > 0.0 && (q.x / q.w).abs() <= 0.9 && (q.y / q.w).abs() <= 0.9
            })
        };
        for _ in 0..40 {
            let mid = 0.5 * (near + far);
            if fits(mid) { far = mid } else { near = mid }
        }
        at(far)
    }

    /// World to camera (right-handed, looking down −z).
    pub fn view(&self) -> Matrix4<f32> {
        Matrix4::look_at_rh(&self.eye, &self.target, &self.up)
    }

    /// Camera to clip space, depth mapped to 0 (near) .. 1 (far).
    pub fn projection(&self, aspect: f32) -> Matrix4<f32> {
        let f = 1.0 / (self.fov_y * 0.5).tan();
        let (n, fa) = (self.near, self.far);
        Matrix4::new(
            f / aspect,
            0.0,
            0.0,
            0.0, //
            0.0,
            f,
            0.0,
            0.0, //
            0.0,
            0.0,
            fa / (n - fa),
            n * fa / (n - fa), //
            0.0,
            0.0,
            -1.0,
            0.0,
        )
    }

    /// World to clip space.
    pub fn view_proj(&self, aspect: f32) -> Matrix4<f32> {
        self.projection(aspect) * self.view()
    }

    /// The pixel (x right, y down, continuous) and depth (0..1) of a world point, or `None`
    /// behind the eye.
    pub fn project(&self, p: &Point3<f32>, width: u32, height: u32) -> Option<([f32; 2], f32)> {
        let c = self.view_proj(width as f32 / height as f32) * Vector4::new(p.x, p.y, p.z, 1.0);
        if c.w <= 0.0 {
            return None;
        }
        let ndc = c.xyz() / c.w;
        Some(([(ndc.x + 1.0) * 0.5 * width as f32, (1.0 - ndc.y) * 0.5 * height as f32], ndc.z))
    }

    /// The world ray (origin at the eye, unit direction) through a pixel position.
    pub fn ray(&self, pixel: [f32; 2], width: u32, height: u32) -> (Point3<f32>, Vector3<f32>) {
        let aspect = width as f32 / height as f32;
        let ndc_x = pixel[0] / width as f32 * 2.0 - 1.0;
        let ndc_y = 1.0 - pixel[1] / height as f32 * 2.0;
        let t = (self.fov_y * 0.5).tan();
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(&self.up).normalize();
        let up = right.cross(&forward);
        let d = forward + right * (ndc_x * t * aspect) + up * (ndc_y * t);
        (self.eye, d.normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projected_target_is_the_image_centre_and_rays_invert_projection() {
        let lo = Point3::new(-0.1, -0.2, 0.0);
        let hi = Point3::new(0.1, 0.2, 0.3);
        for v in [View::Iso, View::Front, View::Side, View::Top] {
            let c = Camera::framing(lo, hi, v, 4.0 / 3.0);
            let (px, depth) = c.project(&c.target, 320, 240).unwrap();
            assert!((px[0] - 160.0).abs() < 1e-3 && (px[1] - 120.0).abs() < 1e-3);
            assert!(depth > 0.0 && depth < 1.0);
            let (o, d) = c.ray([37.5, 201.5], 320, 240);
            let p = o + d * 0.7;
            let (q, _) = c.project(&p, 320, 240).unwrap();
            assert!((q[0] - 37.5).abs() < 1e-2 && (q[1] - 201.5).abs() < 1e-2, "{v:?} {q:?}");
            // Every corner of the box projects inside the image.
            for k in 0..8 {
                let p = Point3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let (q, z) = c.project(&p, 320, 240).unwrap();
                assert!(q[0] > 0.0 && q[0] < 320.0 && q[1] > 0.0 && q[1] < 240.0 && z > 0.0 && z < 1.0);
            }
        }
    }

    #[test]
    fn front_view_puts_plus_x_right_and_plus_z_up() {
        let c = Camera::framing(Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0), View::Front, 1.0);
        let (x, _) = c.project(&Point3::new(0.5, 0.0, 0.0), 100, 100).unwrap();
        let (z, _) = c.project(&Point3::new(0.0, 0.0, 0.5), 100, 100).unwrap();
        assert!(x[0] > 50.0 && (x[1] - 50.0).abs() < 1e-3);
        assert!(z[1] < 50.0 && (z[0] - 50.0).abs() < 1e-3);
    }
}

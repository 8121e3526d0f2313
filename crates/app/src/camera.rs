//! The viewport's orbit camera: a target, a distance and two angles, z up in the display frame.
//!
//! In: the object (to frame it), pointer drags and wheel steps. Out: the renderer's [`Camera`].

use nalgebra::{Point3, Rotation3, Vector3};
use semgrasp_core::semantics::ObjectModel;
use semgrasp_render::Camera;

/// An orbit camera about a target, z up in the display frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// The point orbited.
    pub target: Point3<f32>,
    /// Azimuth (rad, about z).
    pub yaw: f32,
    /// Elevation (rad).
    pub pitch: f32,
    /// Distance from the target.
    pub distance: f32,
}

impl OrbitCamera {
    /// Frames the object from the iso direction.
    pub fn framing(model: &ObjectModel) -> OrbitCamera {
        let (lo, hi) = model.mesh.bounds().unwrap_or((Point3::origin(), Point3::new(0.1, 0.1, 0.1)));
        let c = Camera::framing(lo.cast(), hi.cast(), semgrasp_render::View::Iso, 1.6);
        let d = c.eye - c.target;
        OrbitCamera {
            target: c.target,
            yaw: d.y.atan2(d.x),
            pitch: (d.z / d.norm()).asin(),
            distance: d.norm() * 1.15,
        }
    }

    /// Rotates by a pointer drag (pixels).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.01;
        self.pitch = (self.pitch + dy * 0.01).clamp(-1.55, 1.55);
    }

    /// Moves the target in the view plane by a drag of (dx, dy) pixels in a view `height` high.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let c = self.camera(None);
        let forward = (c.target - c.eye).normalize();
        let right = forward.cross(&Vector3::z()).normalize();
        let up = right.cross(&forward);
        let scale = 2.0 * self.distance * (c.fov_y * 0.5).tan() / height.max(1.0);
        self.target += (-right * dx + up * dy) * scale;
    }

    /// Zooms by a scroll amount (positive: closer).
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-scroll * 0.002).exp()).clamp(1e-3, 100.0);
    }

    /// The render camera, in the object frame; `stand` rotates the display so that a stable
    /// plane's outward normal points down (−z), the object resting on it.
    pub fn camera(&self, stand: Option<Vector3<f64>>) -> Camera {
        let dir = Vector3::new(
            self.pitch.cos() * self.yaw.cos(),
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
        );
        let to_object = stand
            .and_then(|n| Rotation3::rotation_between(&n.cast::<f32>(), &-Vector3::z()))
            .map_or(Rotation3::identity(), |r| r.inverse());
        let eye = self.target + dir * self.distance;
        let about = |p: Point3<f32>| self.target + to_object * (p - self.target);
        Camera {
            eye: about(eye),
            target: self.target,
            up: to_object * Vector3::z(),
            fov_y: 35f32.to_radians(),
            near: self.distance * 0.01,
            far: self.distance * 20.0,
        }
    }
}

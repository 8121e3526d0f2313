//! Approach arrows: for the best grasps shown, a short arrow along the hand's approach that ends
//! where the hand meets the object (where the approach line through its contacts' centroid
//! enters the surface), coloured by the grasp's quality.
//!
//! In: each grasp's approach direction, its contact points and its quality (ε). Out: arrow
//! lines in the draw list, and the colour scale ([`palette::quality`]) for the legend.

use super::palette;
use nalgebra::Vector3;
use semgrasp_render::{Line, RenderScene};

/// One grasp's arrow.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrow {
    /// Where it ends (object frame): on the object.
    pub tip: Vector3<f64>,
    /// The approach direction (unit; the hand moves along it).
    pub direction: Vector3<f64>,
    /// Quality in [0, 1] along the colour scale.
    pub quality: f64,
}

impl Arrow {
    /// The arrow of a grasp: its contacts' centroid (the palm's position where it has none),
    /// the approach, and ε scaled by `best` (the best ε shown).
    pub fn of(
        contacts: &[Vector3<f64>],
        palm: Vector3<f64>,
        approach: Vector3<f64>,
        epsilon: f64,
        best: f64,
    ) -> Option<Arrow> {
        let direction = approach.try_normalize(1e-12)?;
        let tip = if contacts.is_empty() {
            palm
        } else {
            contacts.iter().sum::<Vector3<f64>>() / contacts.len() as f64
        };
        let quality = if best > 0.0 { (epsilon / best).clamp(0.0, 1.0) } else { 0.0 };
        Some(Arrow { tip, direction, quality })
    }

    /// The arrow moved back along its line to where that line enters the object (`hit`: the
    /// first surface hit of a ray, distance along it), so it ends on the surface, not inside;
    /// `reach` bounds the search (the object's size). Unchanged when the line misses.
    pub fn onto_surface(
        mut self,
        reach: f64,
        hit: impl Fn(&nalgebra::Point3<f64>, &Vector3<f64>, f64) -> Option<f64>,
    ) -> Arrow {
        let from = nalgebra::Point3::from(self.tip - self.direction * reach);
        if let Some(t) = hit(&from, &self.direction, reach * 2.0) {
            self.tip = from.coords + self.direction * t;
        }
        self
    }
}

/// Adds the arrows, each `length` long with a head a quarter of that.
pub fn add_approach_arrows(scene: &mut RenderScene, arrows: &[Arrow], length: f64) {
    for a in arrows {
        let colour = palette::quality(a.quality);
        let tail = a.tip - a.direction * length;
        let f = |v: Vector3<f64>| -> [f32; 3] { [v.x as f32, v.y as f32, v.z as f32] };
        scene.lines.push(Line { a: f(tail), b: f(a.tip), colour });
        // The head: four barbs about the direction.
        let side = a.direction.cross(&Vector3::x()).try_normalize(1e-6).unwrap_or_else(Vector3::y);
        let up = a.direction.cross(&side);
        for s in [side, -side, up, -up] {
            let barb = a.tip - a.direction * (length * 0.25) + s * (length * 0.1);
            scene.lines.push(Line { a: f(barb), b: f(a.tip), colour });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arrow_ends_at_the_contacts_and_points_along_the_approach() {
        let contacts = [Vector3::new(0.01, 0.0, 0.0), Vector3::new(-0.01, 0.0, 0.02)];
        let a = Arrow::of(&contacts, Vector3::new(0.0, 0.0, 0.1), Vector3::new(0.0, 0.0, -2.0), 0.05, 0.1)
            .unwrap();
        assert_eq!(a.tip, Vector3::new(0.0, 0.0, 0.01));
        assert_eq!(a.direction, -Vector3::z());
        assert_eq!(a.quality, 0.5);
        let mut scene = RenderScene::default();
        add_approach_arrows(&mut scene, std::slice::from_ref(&a), 0.04);
        assert_eq!(scene.lines.len(), 5);
        let shaft = &scene.lines[0];
        assert!((shaft.a[2] - 0.05).abs() < 1e-7 && (shaft.b[2] - 0.01).abs() < 1e-7, "{shaft:?}");
        for barb in &scene.lines[1..] {
            assert_eq!(barb.b, shaft.b, "every barb meets the tip");
            assert!(barb.a[2] > barb.b[2], "the head points down the approach");
        }
        assert!(Arrow::of(&contacts, Vector3::zeros(), Vector3::zeros(), 0.1, 0.1).is_none());
        // Onto a floor at z = 0.005 (the contacts' centroid is below its surface): the tip rises
        // to where the approach line meets it.
        let floor = |o: &nalgebra::Point3<f64>, d: &Vector3<f64>, max: f64| {
            let t = (0.005 - o.z) / d.z;
            (t >= 0.0 && t <= max).then_some(t)
        };
        let onto = a.clone().onto_surface(0.2, floor);
        assert!((onto.tip - Vector3::new(0.0, 0.0, 0.005)).norm() < 1e-12, "{}", onto.tip);
        let miss = a.clone().onto_surface(0.2, |_: &nalgebra::Point3<f64>, _: &Vector3<f64>, _| None);
        assert_eq!(miss, a);
    }
}

//! Masses for the links a description leaves without inertial data.
//!
//! In: a loaded [`Hand`] (its links' described masses and collision hulls) and optionally the
//! hand's total mass from its datasheet (a sidecar's `mass`). Out: every link that has
//! collision geometry but no mass weighs its hulls' volume at one density — [`DENSITY`], or
//! the density that makes the hand weigh its total — with its centre of mass at the hulls'
//! centroid (`docs/hands.md`, "Link masses"). The planner's gravity torques and the physics
//! check's bodies then carry a weight where the description gives none (the Franka's and the
//! Robotiq's URDFs have no inertials on their fingers).

use super::model::Hand;
use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SharedShape;

/// The density (kg/m³) of a link without inertial data where the hand's total mass is not
/// given: the Franka hand's hulls then weigh 0.74 kg (its datasheet: 0.73 kg).
pub const DENSITY: f64 = 1000.0;

/// A link's hull volume (m³) and centroid (link frame).
fn volume(hulls: &[Vec<Point3<f64>>]) -> (f64, Point3<f64>) {
    let mut v = 0.0;
    let mut moment = Vector3::zeros();
    for pts in hulls {
        let p: Vec<Vector> = pts.iter().map(|q| Vector::new(q.x, q.y, q.z)).collect();
        if let Some(shape) = SharedShape::convex_hull(&p) {
            let props = shape.mass_properties(1.0);
            let c = props.local_com;
            v += props.mass();
            moment += Vector3::new(c.x, c.y, c.z) * props.mass();
        }
    }
    (v, if v > 0.0 { Point3::from(moment / v) } else { Point3::origin() })
}

/// Gives the massless links with geometry their hulls' weight; `total`: the hand's mass (kg),
/// shared by those links after what the description gives. `Err` says why `total` cannot be:
/// it is not above what the description's inertials weigh, or no link is left without one.
pub fn fill(hand: &mut Hand, total: Option<f64>) -> Result<(), String> {
    let described: f64 = hand.links.iter().map(|l| l.mass).sum();
    let massless: Vec<(usize, f64, Point3<f64>)> = hand
        .links
        .iter()
        .enumerate()
        .filter(|(_, l)| l.mass <= 0.0 && !l.convex.is_empty())
        .map(|(i, l)| {
            let (v, c) = volume(&l.convex);
            (i, v, c)
        })
        .filter(|(_, v, _)| *v > 0.0)
        .collect();
    let volume: f64 = massless.iter().map(|(_, v, _)| v).sum();
    let density = match total {
        None => DENSITY,
        Some(t) if !(t.is_finite() && t > described) => {
            return Err(format!(
                "the hand's mass {t} kg must be a number above the {described:.3} kg its description's inertials give"
            ));
        }
        Some(t) if volume <= 0.0 => {
            return Err(format!(
                "the hand's mass {t} kg has no link to go to: every link with collision geometry already has a mass in the description (they weigh {described:.3} kg); remove `mass`, or the inertials it should replace"
            ));
        }
        Some(t) => (t - described) / volume,
    };
    for (i, v, c) in massless {
        hand.links[i].mass = v * density;
        hand.links[i].center_of_mass = c;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 3 × 4 cm box hull: 24 cm³, 24 g at 1000 kg/m³, centroid at its centre.
    #[test]
    fn a_box_hull_weighs_its_volume_at_the_density() {
        let (lo, hi) = (Vector3::new(0.01, -0.015, 0.0), Vector3::new(0.03, 0.015, 0.04));
        let pts: Vec<Point3<f64>> = (0..8)
            .map(|k| {
                let pick = |a: usize, l: f64, h: f64| if k >> a & 1 == 1 { h } else { l };
                Point3::new(pick(0, lo.x, hi.x), pick(1, lo.y, hi.y), pick(2, lo.z, hi.z))
            })
            .collect();
        let (v, c) = volume(&[pts]);
        assert!((v - 24e-6).abs() < 1e-12, "{v}");
        assert!((c - Point3::new(0.02, 0.0, 0.02)).norm() < 1e-12, "{c}");
    }
}

//! Contacts, contact models and the friction table.
//!
//! In: contact points and normals (pointing into the object, `docs/conventions.md`), materials.
//! Out: validated [`Contact`]s and friction coefficients for material pairs.

use super::AnalysisError;
use nalgebra::{Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};

/// How a contact transmits force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ContactModel {
    /// Normal force only (form closure).
    Frictionless,
    /// Coulomb friction, no torsion.
    #[default]
    Point,
    /// Coulomb friction and a torsional moment about the normal bounded by γ·f_n.
    Soft,
}

/// A contact on the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point (object frame, m).
    pub point: Point3<f64>,
    /// Unit normal pointing into the object (the direction the finger pushes).
    pub normal: Unit<Vector3<f64>>,
}

impl Contact {
    /// A contact from a point and a normal, validated: finite values, non-zero normal.
    /// `what` names the contact in errors (e.g. `contacts[2]`).
    pub fn new(point: [f64; 3], normal: [f64; 3], what: &str) -> Result<Contact, AnalysisError> {
        if point.iter().chain(normal.iter()).any(|v| !v.is_finite()) {
            return Err(AnalysisError::Input(format!("{what}: point and normal must be finite numbers")));
        }
        let n = Vector3::from(normal);
        if n.norm() < 1e-12 {
            return Err(AnalysisError::Input(format!("{what}.normal has zero length")));
        }
        Ok(Contact { point: Point3::from(point), normal: Unit::new_normalize(n) })
    }
}

/// Coulomb friction coefficients of material pairs (symmetric). Sources: GraspIt!'s
/// defaults for glass–rubber 1.0, plastic–plastic 0.3, wood–wood 0.4, rubber–rubber 2.0;
/// the others from engineering handbook ranges (dry, static; Engineering ToolBox friction
/// tables), rounded: rubber on plastic, wood, metal, ceramic and cardboard ~0.8–1.0; hard
/// materials on each other 0.2–0.5.
pub const FRICTION_TABLE: &[(&str, &str, f64)] = &[
    ("rubber", "rubber", 2.0),
    ("rubber", "glass", 1.0),
    ("rubber", "plastic", 0.8),
    ("rubber", "metal", 0.9),
    ("rubber", "wood", 0.9),
    ("rubber", "ceramic", 0.8),
    ("rubber", "cardboard", 0.9),
    ("plastic", "plastic", 0.3),
    ("plastic", "glass", 0.3),
    ("plastic", "metal", 0.3),
    ("plastic", "wood", 0.35),
    ("plastic", "ceramic", 0.3),
    ("plastic", "cardboard", 0.4),
    ("metal", "metal", 0.2),
    ("metal", "glass", 0.2),
    ("metal", "wood", 0.3),
    ("metal", "ceramic", 0.2),
    ("metal", "cardboard", 0.3),
    ("wood", "wood", 0.4),
    ("wood", "glass", 0.3),
    ("wood", "ceramic", 0.3),
    ("wood", "cardboard", 0.4),
    ("glass", "glass", 0.2),
    ("glass", "ceramic", 0.2),
    ("glass", "cardboard", 0.3),
    ("ceramic", "ceramic", 0.2),
    ("ceramic", "cardboard", 0.3),
    ("cardboard", "cardboard", 0.5),
];

/// The friction coefficient of two materials, in either order. A material of the mass table
/// (`semantics::material`, e.g. `plastic-shell`) is looked up by its surface.
pub fn friction(a: &str, b: &str) -> Result<f64, AnalysisError> {
    use crate::semantics::material::surface;
    let (a, b) = (surface(a), surface(b));
    FRICTION_TABLE
        .iter()
        .find(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a))
        .map(|t| t.2)
        .ok_or_else(|| {
            let known: std::collections::BTreeSet<&str> =
                FRICTION_TABLE.iter().flat_map(|t| [t.0, t.1]).collect();
            AnalysisError::Input(format!(
                "no friction coefficient for {a:?} on {b:?} (known materials: {})",
                known.into_iter().collect::<Vec<_>>().join(", ")
            ))
        })
}

/// The friction a plan uses for a hand: `given` (`--friction`) when set, else the table's for
/// the hand's material on the object's (`default_object` when the object names none).
pub fn plan_friction(
    given: Option<f64>,
    hand: &str,
    object: Option<&str>,
    default_object: &str,
) -> Result<f64, AnalysisError> {
    match given {
        Some(f) => Ok(f),
        None => friction(hand, object.unwrap_or(default_object)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn table_is_symmetric_and_complete() {
        let mats = ["rubber", "plastic", "metal", "wood", "glass", "ceramic", "cardboard"];
        for a in mats {
            for b in mats {
                assert_eq!(friction(a, b).unwrap(), friction(b, a).unwrap(), "{a}/{b}");
            }
        }
        assert_eq!(friction("Glass", "rubber").unwrap(), 1.0);
        assert!(friction("rubber", "ice").is_err());
    }
}

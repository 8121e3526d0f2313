//! Semantic shape primitives: the shapes a teacher places on an object (`docs/conventions.md`).
//!
//! In: JSON `{"type": "box", "half_extents": [...]}` and the like. Out: validated
//! [`PrimitiveShape`]s with their axis along local z, centred at the origin, a cone's apex at +z.

use serde::{Deserialize, Serialize};

/// A primitive's shape in its own frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum PrimitiveShape {
    /// A box.
    Box {
        /// Half extents along x, y, z (m).
        half_extents: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half its length (m).
        half_height: f64,
    },
    /// A cone along z, apex at `+half_height`.
    Cone {
        /// Base radius (m).
        radius: f64,
        /// Half its height (m).
        half_height: f64,
    },
    /// A capsule along z: half the inner segment's length.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half the inner segment's length (m).
        half_height: f64,
    },
}

impl PrimitiveShape {
    /// Checks every dimension is finite and positive (a capsule's `half_height` may be 0).
    pub fn validate(&self) -> Result<(), String> {
        let dims: Vec<(&str, f64, bool)> = match self {
            PrimitiveShape::Box { half_extents } => {
                half_extents.iter().map(|&h| ("half_extents", h, false)).collect()
            }
            PrimitiveShape::Sphere { radius } => vec![("radius", *radius, false)],
            PrimitiveShape::Cylinder { radius, half_height }
            | PrimitiveShape::Cone { radius, half_height } => {
                vec![("radius", *radius, false), ("half_height", *half_height, false)]
            }
            PrimitiveShape::Capsule { radius, half_height } => {
                vec![("radius", *radius, false), ("half_height", *half_height, true)]
            }
        };
        for (name, v, zero_ok) in dims {
            if !v.is_finite() || v < 0.0 || (v == 0.0 && !zero_ok) {
                return Err(format!("{name} must be a finite positive length in metres, not {v}"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_form_and_validation() {
        let s: PrimitiveShape =
            serde_json::from_str(r#"{"type":"cone","radius":0.02,"half_height":0.05}"#).unwrap();
        assert_eq!(s, PrimitiveShape::Cone { radius: 0.02, half_height: 0.05 });
        assert!(s.validate().is_ok());
        assert!(PrimitiveShape::Sphere { radius: f64::NAN }.validate().is_err());
        assert!(PrimitiveShape::Capsule { radius: 0.01, half_height: 0.0 }.validate().is_ok());
        assert!(PrimitiveShape::Box { half_extents: [0.1, 0.0, 0.1] }.validate().is_err());
    }
}

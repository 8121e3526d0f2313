//! Length units of mesh files and their detection by extent.
//!
//! In: a file's bounding-box diagonal in file units, or the user's `--units`. Out: the unit,
//! the scale to metres and how it was chosen. Detection rule (documented in
//! `docs/conventions.md`): household objects are 1 cm to 1 m, so a diagonal up to 3 file units
//! is metres, up to 30 is centimetres, anything larger is millimetres.

use serde::Serialize;

/// A length unit of a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres (SI, used inside semgrasp).
    M,
    /// Centimetres.
    Cm,
    /// Millimetres (GraspIt! objects, many CAD exports).
    Mm,
}

impl Units {
    /// Metres per file unit.
    pub fn scale(self) -> f64 {
        match self {
            Units::M => 1.0,
            Units::Cm => 0.01,
            Units::Mm => 0.001,
        }
    }
    /// The short name used on the command line and in JSON (`m`, `cm`, `mm`).
    pub fn name(self) -> &'static str {
        match self {
            Units::M => "m",
            Units::Cm => "cm",
            Units::Mm => "mm",
        }
    }
    /// The unit [`Units::name`] names.
    pub fn from_name(name: &str) -> Option<Units> {
        [Units::M, Units::Cm, Units::Mm].into_iter().find(|u| u.name() == name)
    }
    /// The unit a bounding-box diagonal (in file units) most likely means.
    pub fn detect(diagonal: f64) -> Units {
        if diagonal <= 3.0 {
            Units::M
        } else if diagonal <= 30.0 {
            Units::Cm
        } else {
            Units::Mm
        }
    }
}

impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "m" => Ok(Units::M),
            "cm" => Ok(Units::Cm),
            "mm" => Ok(Units::Mm),
            other => Err(format!("unknown unit {other:?}: use m, cm or mm")),
        }
    }
}

/// How the unit of a model was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitSource {
    /// The user said so (`--units`).
    Given,
    /// The file format fixes it (GraspIt! XML objects are in millimetres).
    Format,
    /// Guessed from the extent.
    Detected,
}

#[cfg(test)]
mod tests {
    use super::*;
    /// The documented thresholds themselves: a diagonal of exactly 3 file units is metres and
    /// one just above is centimetres; exactly 30 is centimetres and just above millimetres.
    #[test]
    fn detection_thresholds() {
        let above = |x: f64| f64::from_bits(x.to_bits() + 1);
        assert_eq!(Units::detect(0.3), Units::M);
        assert_eq!(Units::detect(3.0), Units::M);
        assert_eq!(Units::detect(above(3.0)), Units::Cm);
        assert_eq!(Units::detect(25.0), Units::Cm);
        assert_eq!(Units::detect(30.0), Units::Cm);
        assert_eq!(Units::detect(above(30.0)), Units::Mm);
        assert_eq!(Units::detect(250.0), Units::Mm);
    }
}

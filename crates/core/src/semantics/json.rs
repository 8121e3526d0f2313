//! One JSON vocabulary for every file semgrasp reads and writes (`docs/conventions.md`): poses,
//! contacts, and the row-major matrix form of a pose.
//!
//! In: JSON values (annotation files, sidecars, scenes, `--palm`, grasp files). Out: nalgebra
//! isometries after one validation rule, and the JSON forms of poses and contacts. A pose is
//! either a row-major 4×4 matrix or `{translation, rotation: [w, x, y, z]}` (a missing
//! translation is zero, a missing rotation the identity). Every number must be finite; a
//! quaternion must have a norm within [`UNIT_TOLERANCE`] of 1 (it is then normalised); a
//! matrix must be rigid: its rotation block orthonormal with determinant +1 within
//! [`RIGID_TOLERANCE`], its last row `[0, 0, 0, 1]`.

use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// How far a quaternion's norm may be from 1 (rounded decimals in a hand-written file).
pub const UNIT_TOLERANCE: f64 = 1e-3;
/// How far a matrix's rotation block may be from orthonormal (largest entry of RᵀR − I), and
/// its determinant from 1.
pub const RIGID_TOLERANCE: f64 = 1e-6;

/// A pose that is not one: what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("pose: {0}")]
pub struct PoseError(pub String);

/// A pose as written in JSON.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseJson {
    /// `{translation, rotation}`: metres, and a unit quaternion `[w, x, y, z]`.
    Parts {
        /// Metres.
        translation: [f64; 3],
        /// `[w, x, y, z]`.
        rotation: [f64; 4],
    },
    /// A row-major homogeneous 4×4 matrix.
    Matrix([[f64; 4]; 4]),
}

impl PoseJson {
    /// The `{translation, rotation}` form of an isometry (what semgrasp writes).
    pub fn from_isometry(p: &Isometry3<f64>) -> PoseJson {
        let q = p.rotation.quaternion();
        PoseJson::Parts { translation: p.translation.vector.into(), rotation: [q.w, q.i, q.j, q.k] }
    }

    /// The isometry, after the module's validation rule.
    pub fn to_isometry(&self) -> Result<Isometry3<f64>, PoseError> {
        match self {
            PoseJson::Parts { translation, rotation } => {
                if translation.iter().chain(rotation).any(|v| !v.is_finite()) {
                    return Err(PoseError("every number must be finite".into()));
                }
                let [w, x, y, z] = *rotation;
                let q = Quaternion::new(w, x, y, z);
                if (q.norm() - 1.0).abs() > UNIT_TOLERANCE {
                    return Err(PoseError(format!(
                        "rotation {rotation:?} is not a unit quaternion [w, x, y, z] (norm {})",
                        q.norm()
                    )));
                }
                Ok(Isometry3::from_parts(
                    Translation3::from(Vector3::from(*translation)),
                    UnitQuaternion::from_quaternion(q),
                ))
            }
            PoseJson::Matrix(m) => {
                if m.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(PoseError("every number must be finite".into()));
                }
                if m[3] != [0.0, 0.0, 0.0, 1.0] {
                    return Err(PoseError(format!(
                        "the last row of a pose matrix must be [0, 0, 0, 1], not {:?}",
                        m[3]
                    )));
                }
                let r = Matrix3::from_fn(|i, j| m[i][j]);
                let off = (r.transpose() * r - Matrix3::identity()).abs().max();
                let det = r.determinant();
                if off > RIGID_TOLERANCE || (det - 1.0).abs() > RIGID_TOLERANCE {
                    return Err(PoseError(format!(
                        "the pose matrix is not rigid (rotation block off orthonormal by {off:.2e}, determinant {det}): no scale, shear or mirror"
                    )));
                }
                let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
                Ok(Isometry3::from_parts(Translation3::new(m[0][3], m[1][3], m[2][3]), rot))
            }
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PartsJson {
    #[serde(default)]
    translation: [f64; 3],
    #[serde(default = "identity")]
    rotation: [f64; 4],
}

fn identity() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

impl<'de> Deserialize<'de> for PoseJson {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let v = serde_json::Value::deserialize(d)?;
        match v {
            serde_json::Value::Array(_) => {
                serde_json::from_value::<[[f64; 4]; 4]>(v).map(PoseJson::Matrix).map_err(|e| {
                    D::Error::custom(format!("a pose matrix is 4 rows of 4 numbers, row-major ({e})"))
                })
            }
            serde_json::Value::Object(_) => serde_json::from_value::<PartsJson>(v)
                .map(|p| PoseJson::Parts { translation: p.translation, rotation: p.rotation })
                .map_err(|e| {
                    D::Error::custom(format!(
                        "a pose is {{\"translation\": [x, y, z], \"rotation\": [w, x, y, z]}} ({e})"
                    ))
                }),
            _ => Err(D::Error::custom(
                "a pose is a row-major 4×4 matrix or {\"translation\": [x, y, z], \"rotation\": [w, x, y, z]}",
            )),
        }
    }
}

impl Serialize for PoseJson {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Parts<'a> {
            translation: &'a [f64; 3],
            rotation: &'a [f64; 4],
        }
        match self {
            PoseJson::Parts { translation, rotation } => Parts { translation, rotation }.serialize(s),
            PoseJson::Matrix(m) => m.serialize(s),
        }
    }
}

/// An isometry as a row-major 4×4 matrix.
pub fn matrix(p: &Isometry3<f64>) -> [[f64; 4]; 4] {
    let h = p.to_homogeneous();
    std::array::from_fn(|i| std::array::from_fn(|j| h[(i, j)]))
}

/// A contact on the object as JSON: a point of the object surface (object frame, m), the
/// unit normal **into** the object, and the hand link that touches it (empty where none is
/// named, as in a contacts file given to `analyze`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactJson {
    /// Object frame, metres.
    pub point: [f64; 3],
    /// Into the object.
    pub normal: [f64; 3],
    /// The touching link.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub link: String,
}

impl ContactJson {
    /// From a point, a normal and a link name.
    pub fn new(point: &Point3<f64>, normal: &Vector3<f64>, link: &str) -> ContactJson {
        ContactJson { point: point.coords.into(), normal: (*normal).into(), link: link.to_string() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Isometry3<f64>, String> {
        let p: PoseJson = serde_json::from_str(text).map_err(|e| e.to_string())?;
        p.to_isometry().map_err(|e| e.to_string())
    }

    #[test]
    fn both_forms_give_the_same_isometry() {
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1);
        let iso = Isometry3::from_parts(Translation3::new(0.1, -0.02, 0.3), q);
        let parts = serde_json::to_string(&PoseJson::from_isometry(&iso)).unwrap();
        let m = serde_json::to_string(&PoseJson::Matrix(matrix(&iso))).unwrap();
        let (a, b) = (parse(&parts).unwrap(), parse(&m).unwrap());
        assert_eq!(a, iso, "the parts form round-trips exactly");
        assert!((a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12);
        assert_eq!(parse(r#"{"translation": [0, 0, 0.1]}"#).unwrap(), Isometry3::translation(0.0, 0.0, 0.1));
        assert_eq!(
            parse("[[1,0,0,0],[0,1,0,0],[0,0,1,0.1],[0,0,0,1]]").unwrap(),
            Isometry3::translation(0.0, 0.0, 0.1)
        );
    }

    #[test]
    fn non_rigid_matrices_and_non_unit_quaternions_are_refused() {
        for (text, why) in [
            ("[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not rigid"),
            ("[[1,0.1,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not rigid"),
            ("[[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not rigid"),
            ("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]", "last row"),
            ("[[1,0,0,0],[0,1,0,0],[0,0,1,0]]", "4 rows of 4"),
            (r#"{"rotation": [2, 0, 0, 0]}"#, "not a unit quaternion"),
            (r#"{"rotation": [0, 0, 0, 0]}"#, "not a unit quaternion"),
            (r#"{"translation": [0, 0, 0], "rotation": [1, 0, 0, 0], "scale": 2}"#, "unknown field"),
            ("3", "a pose is"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.contains(why), "{text}: {e}");
        }
        // Rounded decimals of a unit quaternion are accepted and normalised.
        let r = parse(r#"{"rotation": [0.7071, 0.7071, 0, 0]}"#).unwrap();
        assert!((r.rotation.quaternion().norm() - 1.0).abs() < 1e-15);
    }
}

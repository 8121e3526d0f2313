//! The teacher's annotations: semantic primitives placed on an object, each with a role.
//!
//! In: the annotation JSON of `docs/cli.md`, `{"primitives": [{"name", "shape", "pose", "role",
//! "tag"}], "stable_planes": [{"name", "normal", "point", "probability"?, "replaces"?}]}` in the
//! object frame (`docs/conventions.md`; `stable_planes` optional). Out: validated
//! [`Annotation`]s and [`ManualPlane`]s ([`AnnotationFile`]), or an error naming the file, the
//! primitive or plane and the field.

use super::manual_plane::ManualPlane;
use super::primitive::PrimitiveShape;
use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What the planner does with a primitive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// No link may come within the contact threshold of it or enter it.
    Obstacle,
    /// A grasp is kept only if one of its object contacts lies in it (or within the threshold).
    MustTouch,
}

pub use super::json::PoseJson;

/// One semantic primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    /// Its name.
    pub name: String,
    /// Its shape (axes along local z).
    pub shape: PrimitiveShape,
    /// Its pose in the object frame.
    pub pose: Isometry3<f64>,
    /// Obstacle or must-touch.
    pub role: Role,
    /// Free text; known: `opening`, `handle`, `rotation_axis`, `part`, `hot`, `fragile`.
    pub tag: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AnnotationJson {
    name: String,
    shape: PrimitiveShape,
    pose: PoseJson,
    role: Role,
    #[serde(default)]
    tag: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlaneJson {
    name: String,
    normal: [f64; 3],
    point: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    probability: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    replaces: Option<usize>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileJson {
    #[serde(default)]
    primitives: Vec<AnnotationJson>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    stable_planes: Vec<PlaneJson>,
}

/// An annotation file: the primitives and the stable planes modelled by hand (checked against
/// the object where it is used: [`ManualPlane::checked`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnnotationFile {
    /// Semantic primitives.
    pub primitives: Vec<Annotation>,
    /// Manual stable planes.
    pub planes: Vec<ManualPlane>,
}

/// An annotation file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum AnnotationError {
    /// The file cannot be read.
    #[error("{path}: cannot read the annotation file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not the annotation JSON, or a bad value.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the primitive and field.
        message: String,
    },
}

/// Parses annotation JSON; `path` names the source in errors.
pub fn parse(text: &str, path: &Path) -> Result<AnnotationFile, AnnotationError> {
    let invalid = |message: String| AnnotationError::Invalid { path: path.to_path_buf(), message };
    let file: FileJson = serde_json::from_str(text).map_err(|e| {
        invalid(format!("not an annotation file {{\"primitives\": [...], \"stable_planes\": [...]}}: {e}"))
    })?;
    let mut out: Vec<Annotation> = Vec::new();
    for (i, a) in file.primitives.into_iter().enumerate() {
        let at = |m: String| invalid(format!("primitives[{i}] ({:?}): {m}", a.name));
        a.shape.validate().map_err(|e| at(format!("shape: {e}")))?;
        let pose = a.pose.to_isometry().map_err(|e| at(e.to_string()))?;
        if out.iter().any(|o| o.name == a.name) {
            return Err(at("another primitive has the same name".into()));
        }
        out.push(Annotation { name: a.name, shape: a.shape, pose, role: a.role, tag: a.tag });
    }
    let mut planes: Vec<ManualPlane> = Vec::new();
    for (i, p) in file.stable_planes.into_iter().enumerate() {
        let at = |m: String| invalid(format!("stable_planes[{i}] ({:?}): {m}", p.name));
        let Some(normal) = super::manual_plane::unit(Vector3::from(p.normal)) else {
            return Err(at(format!("normal {:?} is not a finite nonzero vector", p.normal)));
        };
        if !p.point.iter().all(|x| x.is_finite()) {
            return Err(at(format!("point {:?} is not finite", p.point)));
        }
        if let Some(q) = p.probability
            && !(0.0..=1.0).contains(&q)
        {
            return Err(at(format!("probability {q} is not in [0, 1]")));
        }
        if planes.iter().any(|o| o.name == p.name) {
            return Err(at("another stable plane has the same name".into()));
        }
        planes.push(ManualPlane {
            name: p.name,
            normal,
            point: Point3::from(p.point),
            probability: p.probability,
            replaces: p.replaces,
        });
    }
    Ok(AnnotationFile { primitives: out, planes })
}

/// Reads an annotation file.
pub fn load(path: &Path) -> Result<AnnotationFile, AnnotationError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| AnnotationError::Io { path: path.to_path_buf(), source })?;
    parse(&text, path)
}

/// The annotation JSON of a set of primitives.
pub fn to_json(annotations: &[Annotation]) -> serde_json::Value {
    file_to_json(annotations, &[])
}

/// The annotation JSON of primitives and manual stable planes (`stable_planes` left out when
/// there are none, so files and run fingerprints without them read as before).
pub fn file_to_json(annotations: &[Annotation], planes: &[ManualPlane]) -> serde_json::Value {
    let file = FileJson {
        primitives: annotations
            .iter()
            .map(|a| AnnotationJson {
                name: a.name.clone(),
                shape: a.shape.clone(),
                pose: PoseJson::from_isometry(&a.pose),
                role: a.role,
                tag: a.tag.clone(),
            })
            .collect(),
        stable_planes: planes
            .iter()
            .map(|p| PlaneJson {
                name: p.name.clone(),
                normal: p.normal.into(),
                point: p.point.into(),
                probability: p.probability,
                replaces: p.replaces,
            })
            .collect(),
    };
    serde_json::to_value(file).unwrap_or(serde_json::Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors_name_the_primitive() {
        let text = r#"{"primitives": [{"name": "lid", "shape": {"type": "cylinder", "radius": 0.04,
            "half_height": 0.01}, "pose": {"translation": [0, 0, 0.1], "rotation": [1, 0, 0, 0]},
            "role": "obstacle", "tag": "opening"}]}"#;
        let a = parse(text, Path::new("a.json")).unwrap().primitives;
        assert_eq!(a[0].role, Role::Obstacle);
        assert_eq!(a[0].tag, "opening");
        let back = parse(&to_json(&a).to_string(), Path::new("b.json")).unwrap();
        assert_eq!(a, back.primitives);
        let bad = text.replace("0.04", "-1");
        let e = parse(&bad, Path::new("a.json")).unwrap_err().to_string();
        assert!(e.contains("a.json") && e.contains("primitives[0]") && e.contains("radius"), "{e}");
        let bad = text.replace("[1, 0, 0, 0]", "[0, 0, 0, 0]");
        assert!(parse(&bad, Path::new("a.json")).unwrap_err().to_string().contains("not a unit quaternion"));
        let bad = text.replace("obstacle", "avoid");
        assert!(parse(&bad, Path::new("a.json")).is_err());
    }

    #[test]
    fn stable_planes_round_trip_and_bad_ones_are_named() {
        let text = r#"{"primitives": [], "stable_planes": [{"name": "rim", "normal": [0, 0, 2],
            "point": [0, 0, 0.05]}, {"name": "tilted", "normal": [0.1, 0, -1], "point": [0, 0, -0.05],
            "probability": 0.2, "replaces": 0}]}"#;
        let f = parse(text, Path::new("p.json")).unwrap();
        assert_eq!(f.planes.len(), 2);
        assert_eq!(f.planes[0].normal, Vector3::z());
        assert_eq!((f.planes[1].probability, f.planes[1].replaces), (Some(0.2), Some(0)));
        let back = parse(&file_to_json(&f.primitives, &f.planes).to_string(), Path::new("q.json")).unwrap();
        assert_eq!(f, back);
        // Without planes, the JSON is the primitives' alone (old fingerprints stay valid).
        assert_eq!(file_to_json(&[], &[]).to_string(), r#"{"primitives":[]}"#);
        let e = parse(&text.replace("[0, 0, 2]", "[0, 0, 0]"), Path::new("p.json")).unwrap_err().to_string();
        assert!(e.contains("p.json") && e.contains("stable_planes[0]") && e.contains("normal"), "{e}");
        let e = parse(&text.replace("0.2", "1.5"), Path::new("p.json")).unwrap_err().to_string();
        assert!(e.contains("stable_planes[1]") && e.contains("probability"), "{e}");
        let e = parse(&text.replace("tilted", "rim"), Path::new("p.json")).unwrap_err().to_string();
        assert!(e.contains("same name"), "{e}");
        assert!(
            parse(&text.replace("\"point\": [0, 0, 0.05]", "\"pont\": [0, 0, 0.05]"), Path::new("p"))
                .is_err()
        );
    }
}

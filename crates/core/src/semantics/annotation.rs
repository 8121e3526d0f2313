//! The teacher's annotations: semantic primitives placed on an object, each with a role.
//!
//! In: the annotation JSON of `docs/cli.md`, `{"primitives": [{"name", "shape", "pose", "role",
//! "tag"}]}` in the object frame (`docs/conventions.md`). Out: validated [`Annotation`]s, or an
//! error naming the file, the primitive and the field.

use super::primitive::PrimitiveShape;
use nalgebra::Isometry3;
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
struct FileJson {
    primitives: Vec<AnnotationJson>,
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
pub fn parse(text: &str, path: &Path) -> Result<Vec<Annotation>, AnnotationError> {
    let invalid = |message: String| AnnotationError::Invalid { path: path.to_path_buf(), message };
    let file: FileJson = serde_json::from_str(text)
        .map_err(|e| invalid(format!("not an annotation file {{\"primitives\": [...]}}: {e}")))?;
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
    Ok(out)
}

/// Reads an annotation file.
pub fn load(path: &Path) -> Result<Vec<Annotation>, AnnotationError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| AnnotationError::Io { path: path.to_path_buf(), source })?;
    parse(&text, path)
}

/// The annotation JSON of a set of primitives.
pub fn to_json(annotations: &[Annotation]) -> serde_json::Value {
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
        let a = parse(text, Path::new("a.json")).unwrap();
        assert_eq!(a[0].role, Role::Obstacle);
        assert_eq!(a[0].tag, "opening");
        let back = parse(&to_json(&a).to_string(), Path::new("b.json")).unwrap();
        assert_eq!(a, back);
        let bad = text.replace("0.04", "-1");
        let e = parse(&bad, Path::new("a.json")).unwrap_err().to_string();
        assert!(e.contains("a.json") && e.contains("primitives[0]") && e.contains("radius"), "{e}");
        let bad = text.replace("[1, 0, 0, 0]", "[0, 0, 0, 0]");
        assert!(parse(&bad, Path::new("a.json")).unwrap_err().to_string().contains("not a unit quaternion"));
        let bad = text.replace("obstacle", "avoid");
        assert!(parse(&bad, Path::new("a.json")).is_err());
    }
}

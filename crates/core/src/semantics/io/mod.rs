//! Mesh file readers. Each format has its own file; this one dispatches on the extension.
//!
//! In: a path (or bytes and a name, for the parsers). Out: a [`Mesh`] in file units, the
//! warnings met on the way, and for GraspIt! object XML the mass it states. Every error names
//! the file and the line or byte offset.

pub mod graspit;
pub mod iv;
mod iv_tree;
pub mod mtl;
pub mod obj;
pub mod ply;
pub mod stl;
mod tokens;

use super::{Mesh, MeshError, Units};
use std::path::Path;

/// What a reader returns.
#[derive(Debug, Default)]
pub struct Loaded {
    /// The mesh in file units.
    pub mesh: Mesh,
    /// Non-fatal problems (missing materials, dropped attributes, ...).
    pub warnings: Vec<String>,
    /// A unit the format fixes (GraspIt! XML and Inventor objects are millimetres).
    pub format_units: Option<Units>,
    /// A mass the file states, in kilograms.
    pub mass: Option<f64>,
    /// A material name the file states.
    pub material: Option<String>,
}

/// The formats semgrasp reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ (+ MTL).
    Obj,
    /// Stanford PLY, ASCII or binary.
    Ply,
    /// STL, ASCII or binary.
    Stl,
    /// Open Inventor 2 ASCII (the GraspIt! subset).
    Iv,
    /// GraspIt! graspable-body XML (names an `.iv` file and the mass in grams).
    GraspitXml,
}

impl Format {
    /// The format a path's extension names.
    pub fn of(path: &Path) -> Result<Format, MeshError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Ok(Format::Obj),
            "ply" => Ok(Format::Ply),
            "stl" => Ok(Format::Stl),
            "iv" => Ok(Format::Iv),
            "xml" => Ok(Format::GraspitXml),
            _ => Err(MeshError::UnknownFormat { file: path.to_path_buf(), ext }),
        }
    }
}

pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, MeshError> {
    std::fs::read(path).map_err(|source| MeshError::Io { file: path.to_path_buf(), source })
}

/// Reads a mesh file of any supported format.
pub fn read(path: &Path) -> Result<Loaded, MeshError> {
    match Format::of(path)? {
        Format::Obj => obj::read(path),
        Format::Ply => Ok(Loaded { mesh: ply::parse(&read_bytes(path)?, path)?, ..Default::default() }),
        Format::Stl => Ok(Loaded { mesh: stl::parse(&read_bytes(path)?, path)?, ..Default::default() }),
        Format::Iv => {
            let (mesh, warnings) = iv::parse(&read_bytes(path)?, path)?;
            Ok(Loaded { mesh, warnings, ..Default::default() })
        }
        Format::GraspitXml => graspit::read(path),
    }
}

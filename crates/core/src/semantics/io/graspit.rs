//! GraspIt! graspable-body XML: `<mass>` in grams, `<material>`, `<geometryFile>` naming an
//! Inventor (or other mesh) file relative to the XML.
//!
//! In: the XML path. Out: the geometry it names, with the stated mass (converted to kg) and
//! material; GraspIt! geometry is in millimetres.

use super::{Loaded, read_bytes};
use crate::semantics::{MeshError, Units};
use std::path::Path;

/// Reads a GraspIt! object XML and the geometry it names.
pub fn read(path: &Path) -> Result<Loaded, MeshError> {
    let bytes = read_bytes(path)?;
    let text = String::from_utf8_lossy(&bytes);
    let doc = roxmltree::Document::parse(&text)
        .map_err(|e| MeshError::parse(path, e.pos().row as usize, format!("not well-formed XML: {e}")))?;
    let find = |tag: &str| doc.descendants().find(|n| n.has_tag_name(tag));
    let line_of = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row as usize;
    let geom = find("geometryFile")
        .ok_or_else(|| MeshError::parse(path, 1, "no <geometryFile> element: not a GraspIt! object"))?;
    let geom_name = geom.text().unwrap_or("").trim();
    if geom_name.is_empty() {
        return Err(MeshError::parse(path, line_of(geom), "<geometryFile> is empty"));
    }
    let geom_path = path.parent().unwrap_or(Path::new(".")).join(geom_name);
    // The geometry must be a mesh: an XML here (the file itself, or another object's XML)
    // would recurse without end.
    if super::Format::of(&geom_path).ok() == Some(super::Format::GraspitXml) {
        return Err(MeshError::parse(
            path,
            line_of(geom),
            format!("<geometryFile> {geom_name:?} is an XML file, not a mesh (.iv, .obj, .ply, .stl)"),
        ));
    }
    let mut loaded = super::read(&geom_path)?;
    if let Some(m) = find("mass") {
        let t = m.text().unwrap_or("").trim();
        let grams: f64 = t
            .parse()
            .map_err(|_| MeshError::parse(path, line_of(m), format!("<mass> {t:?} is not a number")))?;
        if !(grams.is_finite() && grams > 0.0) {
            return Err(MeshError::parse(path, line_of(m), format!("<mass> {t} must be positive grams")));
        }
        loaded.mass = Some(grams / 1000.0);
    }
    loaded.material = find("material").and_then(|n| n.text()).map(|s| s.trim().to_string());
    loaded.format_units = Some(Units::Mm);
    Ok(loaded)
}

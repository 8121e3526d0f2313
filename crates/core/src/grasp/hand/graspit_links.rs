//! A GraspIt! robot's link geometry: each link's XML names its Inventor file, mass and centre of
//! gravity (in millimetres and grams); the link gets that geometry as visual and collision
//! shapes, with their convex hulls. Used by [`super::graspit`].

use super::HandError;
use super::geometry::{MeshCache, convex_hull_points};
use super::model::{Geometry, Link, Shape};
use super::urdf::UrdfOptions;
use nalgebra::{Isometry3, Vector3};
use std::path::Path;

/// GraspIt!'s millimetre, in metres.
pub(super) const MM: f64 = 0.001;

/// A link file's geometry and inertial data.
pub(super) struct LinkData {
    pub(super) geoms: Vec<Geometry>,
    pub(super) mass: f64,
    pub(super) cog: nalgebra::Point3<f64>,
}

pub(super) fn link_geometry(
    xml: &Path,
    hand_file: &Path,
    link: &str,
    opts: &UrdfOptions,
    cache: &mut MeshCache,
) -> Result<LinkData, HandError> {
    let body =
        std::fs::read_to_string(xml).map_err(|source| HandError::Io { file: xml.to_path_buf(), source })?;
    let doc = roxmltree::Document::parse(&body)
        .map_err(|e| HandError::format(xml, format!("line {}: not well-formed XML: {e}", e.pos().row)))?;
    let geom = doc
        .descendants()
        .find(|n| n.has_tag_name("geometryFile"))
        .and_then(|n| n.text())
        .map(str::trim)
        .ok_or_else(|| HandError::element(xml, "root", "no <geometryFile>"))?;
    let path = xml.parent().unwrap_or(Path::new(".")).join(geom);
    if !path.is_file() {
        return Err(HandError::element(
            hand_file,
            format!("link {link:?}"),
            format!("geometry file {} does not exist", path.display()),
        ));
    }
    let num = |tag: &str| {
        doc.descendants().find(|n| n.has_tag_name(tag)).and_then(|n| n.text()).map(str::trim).unwrap_or("")
    };
    // GraspIt! link files give the mass in grams and the centre of gravity in mm.
    let mass =
        num("mass").parse::<f64>().ok().filter(|m| m.is_finite() && *m >= 0.0).map_or(0.0, |g| g / 1000.0);
    let cog: Vec<f64> = num("cog").split_whitespace().filter_map(|x| x.parse().ok()).collect();
    let cog = if cog.len() == 3 {
        nalgebra::Point3::new(cog[0] * MM, cog[1] * MM, cog[2] * MM)
    } else {
        nalgebra::Point3::origin()
    };
    if !opts.meshes {
        return Ok(LinkData { geoms: Vec::new(), mass, cog });
    }
    let mesh = cache.load(&path, Vector3::repeat(MM)).map_err(|e| HandError::Mesh {
        file: hand_file.to_path_buf(),
        link: link.to_string(),
        source: Box::new(e),
    })?;
    Ok(LinkData {
        geoms: vec![Geometry {
            origin: Isometry3::identity(),
            shape: Shape::Mesh { file: path, scale: Vector3::repeat(MM), mesh },
        }],
        mass,
        cog,
    })
}

pub(super) fn add_link(
    links: &mut Vec<Link>,
    name: String,
    parent_joint: Option<usize>,
    data: LinkData,
    file: &Path,
) -> Result<usize, HandError> {
    let geoms = data.geoms;
    let convex = geoms.iter().map(|g| convex_hull_points(g, file, &name)).collect::<Result<Vec<_>, _>>()?;
    links.push(Link {
        name,
        parent_joint,
        visuals: geoms.clone(),
        collisions: geoms,
        convex,
        mass: data.mass,
        center_of_mass: data.cog,
    });
    Ok(links.len() - 1)
}

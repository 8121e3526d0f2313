//! The material table: what an object is made of, how its mass is spread, and the surface its
//! friction is looked up by.
//!
//! In: a material name (`--material`, `db add --material`, a GraspIt! XML's `<material>`). Out:
//! a [`Material`]: its [`Body`] (a solid of a density, or a thin shell of a wall thickness and a
//! density) and its surface, one of the friction table's materials
//! (`grasp::analysis::contact::friction`). The body gives an object's mass when none is given,
//! and always the distribution of the mass: a shell puts it on the surface, which moves the
//! centre of mass and the inertia of anything that is not symmetric (and a shell needs no
//! closed mesh). [`shell_properties`] integrates a triangle surface in closed form.
//! `docs/conventions.md` ("Mass") lists the table and why each figure.

use super::Mesh;
use super::mass::MassProperties;
use nalgebra::{Matrix3, Point3, Vector3};

/// How an object's mass is spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Body {
    /// Solid throughout: mass = density × volume.
    Solid {
        /// kg/m³.
        density: f64,
    },
    /// A thin wall on the surface, empty inside: mass = density × thickness × area.
    Shell {
        /// Of the wall, kg/m³.
        density: f64,
        /// Of the wall, m.
        thickness: f64,
    },
}

impl Default for Body {
    /// The default material's body ([`DEFAULT_MATERIAL`]).
    fn default() -> Self {
        MATERIALS[0].body
    }
}

impl Body {
    /// Mass per unit of the measure it spreads over: kg/m³ of volume (solid) or kg/m² of
    /// surface (shell).
    pub fn per_measure(&self) -> f64 {
        match *self {
            Body::Solid { density } => density,
            Body::Shell { density, thickness } => density * thickness,
        }
    }

    /// Positive, finite numbers.
    pub fn is_valid(&self) -> bool {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        match *self {
            Body::Solid { density } => ok(density),
            Body::Shell { density, thickness } => ok(density) && ok(thickness),
        }
    }
}

/// One row of the material table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// The name the user gives.
    pub name: &'static str,
    /// The surface for friction (a material of the friction table).
    pub surface: &'static str,
    /// How the mass is spread.
    pub body: Body,
    /// What it stands for.
    pub what: &'static str,
}

/// Default density, kg/m³: water, a fair guess for filled household containers (the default
/// material's).
pub const DEFAULT_DENSITY: f64 = 1000.0;

/// The material an object is taken to be when neither it nor its mass is known.
pub const DEFAULT_MATERIAL: &str = "filled";

const fn solid(name: &'static str, surface: &'static str, density: f64, what: &'static str) -> Material {
    Material { name, surface, body: Body::Solid { density }, what }
}

const fn shell(
    name: &'static str,
    surface: &'static str,
    density: f64,
    thickness: f64,
    what: &'static str,
) -> Material {
    Material { name, surface, body: Body::Shell { density, thickness }, what }
}

/// The table; the first row is the default.
pub const MATERIALS: &[Material] = &[
    solid("filled", "plastic", DEFAULT_DENSITY, "a container filled with water-like contents (the default)"),
    solid("plastic", "plastic", 1050.0, "solid plastic (ABS, polystyrene: 1040–1060 kg/m³)"),
    solid("rubber", "rubber", 1100.0, "solid rubber"),
    solid("wood", "wood", 600.0, "solid wood (pine 500, oak 750 kg/m³)"),
    solid("metal", "metal", 7850.0, "solid steel"),
    solid("aluminium", "metal", 2700.0, "solid aluminium"),
    solid("glass", "glass", 2500.0, "solid glass"),
    solid("ceramic", "ceramic", 2400.0, "stoneware, porcelain"),
    solid("foam", "plastic", 30.0, "expanded polystyrene"),
    solid(
        "dry-goods",
        "cardboard",
        200.0,
        "a box of dry food (crackers, cereal, pasta: 150–250 kg/m³ packed)",
    ),
    shell("cardboard", "cardboard", 700.0, 0.5e-3, "an empty box of 0.5 mm folding boxboard"),
    shell("plastic-shell", "plastic", 950.0, 0.8e-3, "an empty blow-moulded bottle, 0.8 mm HDPE wall"),
    shell("metal-shell", "metal", 7850.0, 0.2e-3, "an empty tin can, 0.2 mm steel wall"),
    shell("glass-shell", "glass", 2500.0, 3e-3, "an empty glass jar or bottle, 3 mm wall"),
];

/// A name the table does not have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown material {name:?} (known: {known})")]
pub struct UnknownMaterial {
    /// The name given.
    pub name: String,
    /// The table's names.
    pub known: String,
}

/// The table's row for `name` (any case).
pub fn material(name: &str) -> Result<&'static Material, UnknownMaterial> {
    let lower = name.trim().to_ascii_lowercase();
    MATERIALS.iter().find(|m| m.name == lower).ok_or_else(|| UnknownMaterial {
        name: name.to_string(),
        known: MATERIALS.iter().map(|m| m.name).collect::<Vec<_>>().join(", "),
    })
}

/// The friction surface of a material name: the table's for its rows, the name itself otherwise
/// (a friction-table material such as a hand's `rubber`).
pub fn surface(name: &str) -> String {
    material(name).map(|m| m.surface.to_string()).unwrap_or_else(|_| name.trim().to_ascii_lowercase())
}

/// Area, centre and unit-density inertia of a surface: the shell's mass properties per kg/m² of
/// wall (`volume` holds the area). Exact for the triangles: each triangle's second moment is
/// A/12 · (Σ vᵢvᵢᵀ + s sᵀ) with s = Σ vᵢ, accumulated about the vertex centroid. `None` for
/// a surface of no area.
pub fn shell_properties(mesh: &Mesh) -> Option<MassProperties> {
    let n = mesh.positions.len().max(1) as f64;
    let r = mesh.positions.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let (mut area, mut first, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize].coords - r);
        let ta = 0.5 * (b - a).cross(&(c - a)).norm();
        let s = a + b + c;
        area += ta;
        first += s * (ta / 3.0);
        second +=
            (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose()) * (ta / 12.0);
    }
    if !(area > 0.0 && area.is_finite()) {
        return None;
    }
    let centre = first / area;
    // Second moment about the centre (parallel axes), then the inertia tensor.
    let about = second - centre * centre.transpose() * area;
    let inertia = Matrix3::identity() * about.trace() - about;
    Some(MassProperties { volume: area, center_of_mass: Point3::from(centre + r), unit_inertia: inertia })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_surface_is_in_the_friction_table_and_names_are_unique() {
        for (i, m) in MATERIALS.iter().enumerate() {
            assert!(m.body.is_valid(), "{}", m.name);
            assert!(crate::grasp::analysis::contact::friction("rubber", m.surface).is_ok(), "{}", m.name);
            assert!(MATERIALS[..i].iter().all(|o| o.name != m.name), "{}", m.name);
        }
        assert_eq!(MATERIALS[0].name, DEFAULT_MATERIAL);
        assert_eq!(material("Cardboard").unwrap().surface, "cardboard");
        assert_eq!(surface("plastic-shell"), "plastic");
        assert_eq!(surface("Rubber"), "rubber");
        let e = material("unobtainium").unwrap_err().to_string();
        assert!(e.contains("unobtainium") && e.contains("cardboard"), "{e}");
    }
}

//! `semgrasp inspect [FILE] [--units m|cm|mm] [--mass KG] [--material NAME] [--density D] [--json]`.
//!
//! In: a mesh file (or none: the embedded default mug). Out: a readable summary, or the JSON
//! report documented in `docs/cli.md` (field names are stable; poses and vectors follow
//! `docs/conventions.md`).

use anyhow::Context;
use semgrasp_core::semantics::material::{Body, material};
use semgrasp_core::semantics::stable::PlaneKind;
use semgrasp_core::semantics::{LoadOptions, ObjectModel, Units, default_object};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// The mesh file (.obj, .ply, .stl, .iv, GraspIt! .xml); the embedded default mug if absent.
    pub file: Option<PathBuf>,
    /// The file's length unit (default: the format's, else detected from the extent).
    #[arg(long)]
    pub units: Option<Units>,
    /// The object's mass in kg (default: the file's, else the material's: density × volume, or
    /// a shell's wall × area).
    #[arg(long)]
    pub mass: Option<f64>,
    /// What the object is made of, from the material table (docs/conventions.md, "Mass"): how
    /// its mass is spread (solid or shell) and its friction (default: the file's, else filled).
    #[arg(long)]
    pub material: Option<String>,
    /// A solid of this density in kg/m³ instead of the material's body.
    #[arg(long)]
    pub density: Option<f64>,
    /// Skip decoding the texture.
    #[arg(long)]
    pub no_texture: bool,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

impl InspectArgs {
    pub fn default_object() -> Self {
        InspectArgs {
            file: None,
            units: None,
            mass: None,
            material: None,
            density: None,
            no_texture: false,
            json: false,
        }
    }
}

#[derive(Serialize)]
struct ObbJson {
    center: [f64; 3],
    axes: [[f64; 3]; 3],
    half_extents: [f64; 3],
}

#[derive(Serialize)]
struct PlaneJson {
    point: [f64; 3],
    normal: [f64; 3],
}

#[derive(Serialize)]
struct StableJson {
    kind: PlaneKind,
    normal: [f64; 3],
    point: [f64; 3],
    probability: f64,
    margin: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    axis: Option<Option<[f64; 3]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    members: Option<usize>,
}

#[derive(Serialize)]
struct CleanupJson {
    welded_vertices: usize,
    degenerate_triangles: usize,
    duplicate_triangles: usize,
    unreferenced_vertices: usize,
}

#[derive(Serialize)]
pub struct InspectJson {
    file: String,
    units: &'static str,
    unit_source: semgrasp_core::semantics::UnitSource,
    input_vertices: usize,
    input_triangles: usize,
    vertices: usize,
    triangles: usize,
    cleanup: CleanupJson,
    watertight: bool,
    boundary_edges: usize,
    volume: Option<f64>,
    mass_volume: f64,
    hull_volume: f64,
    mass: f64,
    mass_source: semgrasp_core::semantics::properties::MassSource,
    mass_properties: String,
    material: Option<String>,
    mass_body: String,
    center_of_mass: [f64; 3],
    inertia: [[f64; 3]; 3],
    torque_radius: f64,
    obb: ObbJson,
    middle_planes: Vec<PlaneJson>,
    stable_planes: Vec<StableJson>,
    texture: Option<String>,
    texture_size: Option<[u32; 2]>,
    warnings: Vec<String>,
    seconds: f64,
    texture_seconds: Option<f64>,
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn p3(p: &nalgebra::Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// The JSON report of a model.
pub fn report(m: &ObjectModel) -> InspectJson {
    let p = &m.properties;
    let i = &p.inertia;
    InspectJson {
        file: m.source.clone(),
        units: m.units.name(),
        unit_source: m.unit_source,
        input_vertices: m.input_vertices,
        input_triangles: m.input_triangles,
        vertices: m.mesh.positions.len(),
        triangles: m.mesh.triangles.len(),
        cleanup: CleanupJson {
            welded_vertices: m.cleanup.welded_vertices,
            degenerate_triangles: m.cleanup.degenerate_triangles,
            duplicate_triangles: m.cleanup.duplicate_triangles,
            unreferenced_vertices: m.cleanup.unreferenced_vertices,
        },
        watertight: p.watertight,
        boundary_edges: p.edges.boundary_edges,
        volume: p.volume,
        mass_volume: p.mass_volume,
        hull_volume: p.hull_volume,
        mass: p.mass,
        mass_source: p.mass_source,
        mass_properties: p.mass_method.clone(),
        material: m.material.clone(),
        mass_body: p.mass_body.clone(),
        center_of_mass: p3(&p.center_of_mass),
        inertia: [0, 1, 2].map(|r| [i[(r, 0)], i[(r, 1)], i[(r, 2)]]),
        torque_radius: p.torque_radius,
        obb: ObbJson {
            center: p3(&p.obb.center),
            axes: p.obb.axes.map(|a| v3(&a)),
            half_extents: p.obb.half_extents,
        },
        middle_planes: p
            .middle_planes
            .iter()
            .map(|pl| PlaneJson { point: p3(&pl.point), normal: v3(&pl.normal) })
            .collect(),
        stable_planes: p
            .stable_planes
            .iter()
            .map(|s| StableJson {
                kind: s.kind,
                normal: v3(&s.normal),
                point: p3(&s.point),
                probability: s.probability,
                margin: s.margin,
                axis: (s.kind == PlaneKind::Rolling).then(|| s.axis.map(|a| v3(&a))),
                members: (s.kind == PlaneKind::Rolling).then_some(s.members),
            })
            .collect(),
        texture: m
            .texture
            .as_ref()
            .map(|t| t.path.as_ref().map_or("generated".into(), |p| p.display().to_string())),
        texture_size: m.texture.as_ref().map(|t| [t.image.width(), t.image.height()]),
        warnings: m.warnings.clone(),
        seconds: m.seconds,
        texture_seconds: m.texture_seconds,
    }
}

fn summary(m: &ObjectModel) -> String {
    use std::fmt::Write;
    let p = &m.properties;
    let mut s = String::new();
    let c = &p.center_of_mass;
    let _ = writeln!(s, "{}", m.source);
    let _ = writeln!(s, "  units        {} ({:?})", m.units.name(), m.unit_source);
    let _ = writeln!(
        s,
        "  mesh         {} vertices, {} triangles as read; {} vertices, {} triangles after clean-up",
        m.input_vertices,
        m.input_triangles,
        m.mesh.positions.len(),
        m.mesh.triangles.len()
    );
    if !m.cleanup.is_empty() {
        let r = &m.cleanup;
        let _ = writeln!(
            s,
            "  clean-up     welded {} vertices, dropped {} degenerate and {} duplicate triangles, {} unused vertices",
            r.welded_vertices, r.degenerate_triangles, r.duplicate_triangles, r.unreferenced_vertices
        );
    }
    let _ = writeln!(
        s,
        "  watertight   {}{}",
        if p.watertight { "yes" } else { "no" },
        if p.watertight { String::new() } else { format!(" ({} boundary edges)", p.edges.boundary_edges) }
    );
    match p.volume {
        Some(v) => {
            let _ = writeln!(s, "  volume       {:.2} cm³ (hull {:.2} cm³)", v * 1e6, p.hull_volume * 1e6);
        }
        None => {
            let _ = writeln!(
                s,
                "  volume       open scan: {:.2} cm³ by the fallback (hull {:.2} cm³)",
                p.mass_volume * 1e6,
                p.hull_volume * 1e6
            );
        }
    }
    let _ = writeln!(s, "  mass         {:.4} kg ({:?}); {}", p.mass, p.mass_source, p.mass_method);
    let _ = writeln!(
        s,
        "  body         {}{}",
        p.mass_body,
        m.material.as_ref().map_or(String::new(), |n| format!(" (material {n})"))
    );
    let _ = writeln!(s, "  centre       ({:.5}, {:.5}, {:.5}) m", c.x, c.y, c.z);
    let d = p.inertia.diagonal();
    let _ = writeln!(s, "  inertia diag ({:.3e}, {:.3e}, {:.3e}) kg·m²", d.x, d.y, d.z);
    let _ = writeln!(s, "  torque radius {:.5} m", p.torque_radius);
    let h = p.obb.half_extents;
    let _ = writeln!(s, "  box          {:.4} × {:.4} × {:.4} m", 2.0 * h[0], 2.0 * h[1], 2.0 * h[2]);
    let _ = writeln!(s, "  stable planes {}", p.stable_planes.len());
    for (k, sp) in p.stable_planes.iter().take(12).enumerate() {
        let n = sp.normal;
        let extra = match (sp.kind, sp.axis) {
            (PlaneKind::Rolling, Some(a)) => {
                format!(" rolling about ({:.3}, {:.3}, {:.3}), {} facets", a.x, a.y, a.z, sp.members)
            }
            (PlaneKind::Rolling, None) => format!(" rolling in all directions, {} facets", sp.members),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "    {k:>2}  p={:.4}  normal ({:+.3}, {:+.3}, {:+.3})  margin {:.1} mm{extra}",
            sp.probability,
            n.x,
            n.y,
            n.z,
            sp.margin * 1e3
        );
    }
    if p.stable_planes.len() > 12 {
        let _ = writeln!(s, "    ... {} more", p.stable_planes.len() - 12);
    }
    let _ = writeln!(
        s,
        "  time         {:.1} ms geometry and properties{}",
        m.seconds * 1e3,
        m.texture_seconds.map_or(String::new(), |t| format!(", {:.1} ms texture", t * 1e3))
    );
    s
}

pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    if let Some(d) = args.density.filter(|d| !(d.is_finite() && *d > 0.0)) {
        anyhow::bail!("--density {d} must be a positive number of kg/m³");
    }
    let material = args.material.as_deref().map(material).transpose().context("--material")?;
    let opts = LoadOptions {
        units: args.units,
        mass: args.mass,
        body: args.density.map(|density| Body::Solid { density }),
        material,
        decode_texture: !args.no_texture,
    };
    if let Some(m) = args.mass.filter(|m| !(m.is_finite() && *m > 0.0)) {
        anyhow::bail!("--mass {m} must be a positive number of kg");
    }
    let model = match &args.file {
        Some(f) => ObjectModel::load(f, &opts)?,
        None => default_object::default_model(&opts).context("building the default object")?,
    };
    for w in &model.warnings {
        eprintln!("warning: {w}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report(&model))?);
    } else {
        print!("{}", summary(&model));
    }
    Ok(())
}

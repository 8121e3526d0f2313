//! `semgrasp analyze FILE.json [--json]`: evaluates a grasp given as contacts.
//!
//! In: the JSON of `docs/cli.md` (centre of mass, torque radius or a mesh, friction, cone
//! edges, contact model, mass, gravity, contacts with inward normals). Out: epsilon, its
//! exact-cone upper bound, the wrench-hull volume, the force-closure verdict, the optimal
//! contact forces for the weight, and timings. Every bad field is an error naming it.

use anyhow::{Context, bail};
use nalgebra::{Point3, Vector3, Vector6};
use semgrasp_core::grasp::analysis::forces::{
    ConeForm, ForceProblem, ForceStatus, Objective, closure_margin, solve,
};
use semgrasp_core::grasp::analysis::{Contact, ContactModel, WrenchSpace, epsilon, hull_volume};
use semgrasp_core::semantics::json::ContactJson;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// The grasp JSON file.
    pub file: PathBuf,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

fn default_edges() -> usize {
    8
}
fn default_gamma() -> f64 {
    0.005
}
fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    center_of_mass: [f64; 3],
    torque_radius: Option<f64>,
    mesh: Option<PathBuf>,
    friction: f64,
    #[serde(default = "default_edges")]
    cone_edges: usize,
    #[serde(default)]
    contact_model: ContactModel,
    #[serde(default = "default_gamma")]
    torsional_friction: f64,
    mass: f64,
    #[serde(default = "default_gravity")]
    gravity: [f64; 3],
    #[serde(default)]
    min_normal_force: f64,
    #[serde(default)]
    disturbance: Option<[f64; 6]>,
    objective: Option<Objective>,
    contacts: Vec<ContactJson>,
}

#[derive(Serialize)]
struct Output {
    epsilon: f64,
    epsilon_upper: f64,
    volume: f64,
    force_closure: bool,
    closure_margin: Option<f64>,
    torque_radius: f64,
    objective: Objective,
    status: ForceStatus,
    forces: Vec<[f64; 3]>,
    torsional_moments: Vec<f64>,
    seconds: f64,
}

fn finite(v: &[f64], field: &str) -> anyhow::Result<()> {
    if v.iter().any(|x| !x.is_finite()) {
        bail!("{field} must be finite numbers, got {v:?}");
    }
    Ok(())
}

pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.file)
        .with_context(|| format!("{}: cannot read the file", args.file.display()))?;
    let inp: Input = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a grasp description", args.file.display()))?;
    let file = args.file.display();
    finite(&inp.center_of_mass, "center_of_mass").with_context(|| file.to_string())?;
    finite(&inp.gravity, "gravity").with_context(|| file.to_string())?;
    if !(inp.friction.is_finite() && inp.friction > 0.0) {
        bail!("{file}: friction must be a positive number, got {}", inp.friction);
    }
    if !(inp.mass.is_finite() && inp.mass > 0.0) {
        bail!("{file}: mass must be a positive, finite number of kg, got {}", inp.mass);
    }
    if inp.contacts.is_empty() {
        bail!("{file}: contacts is empty");
    }
    if inp.cone_edges < 3 {
        bail!("{file}: cone_edges must be at least 3, got {}", inp.cone_edges);
    }
    if !(inp.torsional_friction.is_finite() && inp.torsional_friction >= 0.0) {
        bail!("{file}: torsional_friction must be a non-negative number of metres");
    }
    let contacts = inp
        .contacts
        .iter()
        .enumerate()
        .map(|(i, c)| Contact::new(c.point, c.normal, &format!("contacts[{i}]")))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| file.to_string())?;
    let t0 = std::time::Instant::now();
    let com = Point3::from(inp.center_of_mass);
    let rho = match (inp.torque_radius, &inp.mesh) {
        (Some(r), _) if r.is_finite() && r > 0.0 => r,
        (Some(r), _) => bail!("{file}: torque_radius must be positive, got {r}"),
        (None, Some(mesh)) => {
            let path = args.file.parent().unwrap_or(std::path::Path::new(".")).join(mesh);
            // The mesh shares the contacts' frame and unit (metres): no unit detection.
            let opts = LoadOptions {
                decode_texture: false,
                units: Some(semgrasp_core::semantics::Units::M),
                ..Default::default()
            };
            let m = ObjectModel::load(&path, &opts)?;
            m.mesh.positions.iter().map(|p| (p - com).norm()).fold(0.0, f64::max)
        }
        (None, None) => bail!("{file}: give torque_radius or mesh"),
    };
    let space = WrenchSpace {
        center_of_mass: com,
        torque_radius: rho,
        friction: inp.friction,
        cone_edges: inp.cone_edges,
        model: inp.contact_model,
        torsional_friction: inp.torsional_friction,
    };
    let w = space.wrenches(&contacts);
    let q = epsilon(&w).with_context(|| file.to_string())?;
    let epsilon_upper =
        q.facet_normals.iter().map(|u| space.exact_support(&contacts, u)).fold(f64::INFINITY, f64::min);
    let epsilon_upper = if q.epsilon > 0.0 { epsilon_upper } else { 0.0 };
    let volume = hull_volume(&w).with_context(|| file.to_string())?;
    let closure = (inp.contact_model != ContactModel::Frictionless)
        .then(|| closure_margin(&contacts, com, inp.friction))
        .flatten();
    let g = Vector3::from(inp.gravity) * inp.mass;
    let mut external = Vector6::new(g.x, g.y, g.z, 0.0, 0.0, 0.0);
    if let Some(d) = inp.disturbance {
        finite(&d, "disturbance").with_context(|| file.to_string())?;
        external += Vector6::from_column_slice(&d);
    }
    let objective = inp.objective.unwrap_or(Objective::MinTotalNormal);
    let sol = solve(
        &ForceProblem {
            contacts: &contacts,
            center_of_mass: com,
            friction: inp.friction,
            model: inp.contact_model,
            torsional_friction: inp.torsional_friction,
            external,
            min_normal_force: inp.min_normal_force,
            max_normal_force: 10.0 * external.norm() + 1.0,
            torque_rows: Vec::new(),
            objective,
        },
        ConeForm::SecondOrder,
    );
    let out = Output {
        epsilon: q.epsilon,
        epsilon_upper,
        volume,
        force_closure: q.epsilon > 0.0,
        closure_margin: closure,
        torque_radius: rho,
        objective,
        status: sol.status,
        forces: sol.forces,
        torsional_moments: sol.torsional_moments,
        seconds: t0.elapsed().as_secs_f64(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("{file}");
        println!("  epsilon      {:.6} (exact-cone upper bound {:.6})", out.epsilon, out.epsilon_upper);
        println!("  force closure {}  (hull volume {:.3e})", out.force_closure, out.volume);
        println!(
            "  forces       {:?} ({} for {:.3} kg)",
            out.status,
            match out.objective {
                Objective::MinTotalNormal => "min total normal force",
                Objective::MinMaxNormal => "min largest normal force",
                Objective::MinSquared => "min squared forces",
                Objective::MaxMargin => "max cone margin",
            },
            inp.mass
        );
        for (i, f) in out.forces.iter().enumerate() {
            println!("    contact {i}: ({:+.4}, {:+.4}, {:+.4}) N", f[0], f[1], f[2]);
        }
    }
    Ok(())
}

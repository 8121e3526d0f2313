//! A grasp given as contacts, evaluated (`semgrasp analyze`, `semgrasp.analyze`): epsilon, its
//! exact-cone upper bound, the wrench-hull volume, the force-closure verdict and margin, and
//! the optimal contact forces for the weight (and a disturbance).
//!
//! In: an [`AnalyzeInput`] (the analyze JSON of `docs/cli.md`) and the folder its `mesh` is
//! relative to. Out: an [`AnalyzeOutput`], or an error naming the bad field.

use super::forces::{ConeForm, ForceProblem, ForceStatus, Objective, closure_margin, solve};
use super::{AnalysisError, Contact, ContactModel, WrenchSpace, epsilon, hull_volume};
use crate::semantics::json::ContactJson;
use crate::semantics::{LoadOptions, ObjectModel};
use nalgebra::{Point3, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

fn default_edges() -> usize {
    8
}
fn default_gamma() -> f64 {
    0.005
}
fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// The grasp to evaluate (the fields of the analyze JSON).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalyzeInput {
    /// Object frame, m.
    pub center_of_mass: [f64; 3],
    /// The torque radius (m); or give `mesh`.
    pub torque_radius: Option<f64>,
    /// A mesh (metres, the contacts' frame) whose farthest vertex from the centre of mass gives
    /// the torque radius; relative to the input's folder.
    pub mesh: Option<PathBuf>,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Friction-cone edges.
    #[serde(default = "default_edges")]
    pub cone_edges: usize,
    /// Contact model.
    #[serde(default)]
    pub contact_model: ContactModel,
    /// Torsional friction radius (m) of the soft-finger model.
    #[serde(default = "default_gamma")]
    pub torsional_friction: f64,
    /// kg.
    pub mass: f64,
    /// m/s², object frame.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// The least normal force per contact (N).
    #[serde(default)]
    pub min_normal_force: f64,
    /// A wrench added to the weight (N, N·m).
    #[serde(default)]
    pub disturbance: Option<[f64; 6]>,
    /// What the forces minimise.
    pub objective: Option<Objective>,
    /// The contacts, normals into the object.
    pub contacts: Vec<ContactJson>,
}

/// The evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct AnalyzeOutput {
    /// Ferrari–Canny epsilon (linearised cones).
    pub epsilon: f64,
    /// Its exact-cone upper bound.
    pub epsilon_upper: f64,
    /// Volume of the wrench hull.
    pub volume: f64,
    /// Whether epsilon is positive.
    pub force_closure: bool,
    /// The closure margin (exact cones), where friction is modelled.
    pub closure_margin: Option<f64>,
    /// The torque radius used.
    pub torque_radius: f64,
    /// What the forces minimise.
    pub objective: Objective,
    /// The force solver's verdict.
    pub status: ForceStatus,
    /// Contact forces (N, object frame).
    pub forces: Vec<[f64; 3]>,
    /// Torsional moments (N·m) of the soft-finger model.
    pub torsional_moments: Vec<f64>,
    /// Seconds taken.
    pub seconds: f64,
}

fn bad(msg: String) -> AnalysisError {
    AnalysisError::Input(msg)
}

fn finite(v: &[f64], field: &str) -> Result<(), AnalysisError> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(bad(format!("{field} must be finite numbers, got {v:?}")));
    }
    Ok(())
}

/// Why a grasp could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// A bad field, or a degenerate wrench set.
    #[error(transparent)]
    Input(#[from] AnalysisError),
    /// The wrench hull could not be built.
    #[error(transparent)]
    Degenerate(#[from] super::Degenerate),
    /// The mesh did not load.
    #[error(transparent)]
    Mesh(#[from] crate::semantics::MeshError),
}

/// Evaluates `inp`; its `mesh` is found relative to `dir`.
pub fn analyze(inp: &AnalyzeInput, dir: &Path) -> Result<AnalyzeOutput, AnalyzeError> {
    finite(&inp.center_of_mass, "center_of_mass")?;
    finite(&inp.gravity, "gravity")?;
    if !(inp.friction.is_finite() && inp.friction > 0.0) {
        return Err(bad(format!("friction must be a positive number, got {}", inp.friction)).into());
    }
    if !(inp.mass.is_finite() && inp.mass > 0.0) {
        return Err(bad(format!("mass must be a positive, finite number of kg, got {}", inp.mass)).into());
    }
    if inp.contacts.is_empty() {
        return Err(bad("contacts is empty".into()).into());
    }
    if inp.cone_edges < 3 {
        return Err(bad(format!("cone_edges must be at least 3, got {}", inp.cone_edges)).into());
    }
    if !(inp.torsional_friction.is_finite() && inp.torsional_friction >= 0.0) {
        return Err(bad("torsional_friction must be a non-negative number of metres".into()).into());
    }
    let contacts = inp
        .contacts
        .iter()
        .enumerate()
        .map(|(i, c)| Contact::new(c.point, c.normal, &format!("contacts[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    let t0 = std::time::Instant::now();
    let com = Point3::from(inp.center_of_mass);
    let rho = match (inp.torque_radius, &inp.mesh) {
        (Some(r), _) if r.is_finite() && r > 0.0 => r,
        (Some(r), _) => return Err(bad(format!("torque_radius must be positive, got {r}")).into()),
        (None, Some(mesh)) => {
            // The mesh shares the contacts' frame and unit (metres): no unit detection.
            let opts = LoadOptions {
                decode_texture: false,
                units: Some(crate::semantics::Units::M),
                ..Default::default()
            };
            let m = ObjectModel::load(&dir.join(mesh), &opts)?;
            m.mesh.positions.iter().map(|p| (p - com).norm()).fold(0.0, f64::max)
        }
        (None, None) => return Err(bad("give torque_radius or mesh".into()).into()),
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
    let q = epsilon(&w)?;
    let epsilon_upper =
        q.facet_normals.iter().map(|u| space.exact_support(&contacts, u)).fold(f64::INFINITY, f64::min);
    let epsilon_upper = if q.epsilon > 0.0 { epsilon_upper } else { 0.0 };
    let volume = hull_volume(&w)?;
    let closure = (inp.contact_model != ContactModel::Frictionless)
        .then(|| closure_margin(&contacts, com, inp.friction))
        .flatten();
    let g = Vector3::from(inp.gravity) * inp.mass;
    let mut external = Vector6::new(g.x, g.y, g.z, 0.0, 0.0, 0.0);
    if let Some(d) = inp.disturbance {
        finite(&d, "disturbance")?;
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
    Ok(AnalyzeOutput {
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
    })
}

//! What `validate` and `export` read: a plan's JSON ([`read_plan`]: its object read again and
//! decomposed, its hands reloaded from where the plan found them) or an object's current run in
//! a database ([`StoredSet`]), and the object body the physics check simulates.
//!
//! In: a plan file or a database and object name. Out: the plan's fields, an [`ObjectBody`],
//! the hands, and per stored grasp its hand and friction.

use anyhow::{Context, bail};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use semgrasp_core::grasp::analysis::contact::plan_friction;
use semgrasp_core::grasp::hand::{Hand, builtin};
use semgrasp_core::semantics::json::PoseJson;
use semgrasp_core::semantics::{LoadOptions, Mesh, Units};
use semgrasp_store::{ObjectRecord, Store, StoredGrasp, StoredRun};
use semgrasp_validate::{ObjectBody, decompose_cached};
use serde::Deserialize;
use std::path::PathBuf;

/// What validate (and export) read of a plan.
#[derive(Debug, Deserialize)]
pub(crate) struct PlanFile {
    #[serde(default)]
    pub object: String,
    pub source: String,
    pub units: String,
    pub hands: Vec<String>,
    /// What each hand was loaded from (a built-in name or a file); older plans: the names.
    #[serde(default)]
    pub hand_sources: Vec<String>,
    pub friction: Vec<f64>,
    pub mass: f64,
    #[serde(default)]
    pub material: Option<String>,
    pub gravity: [f64; 3],
    pub grasps: Vec<PlanGrasp>,
}

#[derive(Debug, Deserialize)]
pub(crate) struct PlanGrasp {
    pub hand: String,
    pub palm_pose: [[f64; 4]; 4],
    #[serde(default)]
    pub start_palm_pose: Option<[[f64; 4]; 4]>,
    #[serde(default)]
    pub start_dofs: Option<Vec<f64>>,
    pub dofs: Vec<f64>,
    pub theta_ref: Vec<f64>,
    /// The gravity its grip holds against (a resting pose's); older plans: the plan's.
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
}

impl PlanFile {
    /// The gravity grasp `g`'s grip holds against: its own (a resting pose's), else (older
    /// plans) the plan's.
    pub fn gravity_of(&self, g: &PlanGrasp) -> Vector3<f64> {
        Vector3::from(g.gravity.unwrap_or(self.gravity))
    }
}

/// A row-major 4×4 pose as a plan writes it (`PoseJson`'s rigidity checks).
pub(crate) fn isometry(m: &[[f64; 4]; 4], what: &str) -> anyhow::Result<Isometry3<f64>> {
    PoseJson::Matrix(*m).to_isometry().with_context(|| what.to_string())
}

/// The object as the check needs it: the mesh decomposed (cached) and its mass properties.
pub(crate) fn body(
    mesh: &Mesh,
    mass: f64,
    center_of_mass: Point3<f64>,
    inertia: Matrix3<f64>,
) -> anyhow::Result<ObjectBody> {
    let cache = semgrasp_core::grasp::hand::assets::cache_roots().into_iter().next().map(|d| d.join("vhacd"));
    let pieces = decompose_cached(&mesh.positions, &mesh.triangles, cache.as_deref())
        .context("decomposing the object into convex pieces")?;
    Ok(ObjectBody { pieces, mesh: None, mass, center_of_mass, inertia })
}

/// The object a plan names (`source`, `units`, `material` as in its JSON) at `mass`, read
/// again: what `validate PLAN.json` and `plan --validate` both check against.
pub(crate) fn object_from_source(
    source: &str,
    units: &str,
    mass: f64,
    material: Option<&str>,
) -> anyhow::Result<ObjectBody> {
    let Some(units) = Units::from_name(units) else { bail!("unknown units {units:?}") };
    let material = material
        .map(semgrasp_core::semantics::material::material)
        .transpose()
        .context("the plan's material")?;
    let load = LoadOptions {
        units: Some(units),
        mass: Some(mass),
        material,
        decode_texture: false,
        ..Default::default()
    };
    let path = (source != semgrasp_core::semantics::default_object::SOURCE).then(|| PathBuf::from(source));
    let (model, _) = super::load_object(path.as_deref(), &load)?;
    let p = &model.properties;
    body(&model.mesh, p.mass, p.center_of_mass, p.inertia)
}

/// An object's current run in a database as `validate --db` and `export --db` read it: the
/// object (decomposed, cached), the run's gravity, its grasps and the hands that planned them.
pub(crate) struct StoredSet {
    pub object: ObjectRecord,
    pub body: ObjectBody,
    pub gravity: Vector3<f64>,
    pub grasps: Vec<StoredGrasp>,
    /// `(content hash, hand)` of every hand of the grasps.
    pub hands: Vec<(String, Hand)>,
    run: StoredRun,
}

impl StoredSet {
    /// Reads `object`'s current run from `store`.
    pub fn read(store: &Store, object: &str) -> anyhow::Result<StoredSet> {
        let o = store.object(object)?;
        let Some((run, grasps)) = store.grasps(object)? else {
            bail!("object {object} has not been planned (run semgrasp plan --db)");
        };
        let p = &o.properties;
        let inertia = Matrix3::from_fn(|i, j| p.inertia[i][j]);
        let body = body(&o.mesh, o.mass, Point3::from(p.center_of_mass), inertia)?;
        let hands = store.grasp_hands(&grasps)?;
        let gravity = run.gravity();
        Ok(StoredSet { object: o, body, gravity, grasps, hands, run })
    }

    /// The hand of grasp `g` (its index in `hands`) and the friction the run planned it with:
    /// the run's `--friction`, else the hand's and object's materials.
    pub fn hand_and_friction(&self, g: &StoredGrasp) -> anyhow::Result<(usize, f64)> {
        let k = self
            .hands
            .iter()
            .position(|(h, _)| *h == g.hand_hash)
            .with_context(|| format!("grasp {} names hand {} that did not load", g.rank, g.hand))?;
        let hand = &self.hands[k].1;
        let given = self.run.params.get("friction").and_then(serde_json::Value::as_f64);
        let default_material =
            self.run.params.get("default_material").and_then(|m| m.as_str()).unwrap_or("plastic");
        let friction =
            plan_friction(given, &hand.material, self.object.material.as_deref(), default_material)
                .with_context(|| format!("hand {}", hand.name))?;
        Ok((k, friction))
    }
}

/// A plan's JSON read and checked (a positive mass), with its object read again and decomposed
/// (cached) and its hands loaded: what `validate PLAN.json` and `export PLAN.json` start from.
pub(crate) fn read_plan(path: &std::path::Path) -> anyhow::Result<(PlanFile, ObjectBody, Vec<Hand>)> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {name}"))?;
    let plan: PlanFile = serde_json::from_str(&text)
        .with_context(|| format!("{name} is not a plan's JSON (semgrasp plan --json)"))?;
    if !(plan.mass.is_finite() && plan.mass > 0.0) {
        bail!("{name}: the mass {} is not a positive number of kg", plan.mass);
    }
    let object = object_from_source(&plan.source, &plan.units, plan.mass, plan.material.as_deref())
        .with_context(|| format!("{name}'s object"))?;
    let hands: Vec<Hand> = plan
        .hands
        .iter()
        .enumerate()
        .map(|(i, h)| {
            let from = plan.hand_sources.get(i).unwrap_or(h);
            let hand = builtin::load_in(from, &Default::default(), super::hand_path())
                .with_context(|| format!("{name}: loading hand {h} from {from}"))?;
            if hand.name != *h {
                bail!("{name}: {from} now describes hand {}, not the plan's {h}", hand.name);
            }
            Ok(hand)
        })
        .collect::<anyhow::Result<_>>()?;
    Ok((plan, object, hands))
}

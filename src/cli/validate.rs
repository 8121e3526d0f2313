//! `semgrasp validate PLAN.json | --db DB --object NAME [--limit N] [--threads T] [--json]`:
//! the physics check of a plan's grasps (`docs/validation.md`); also `plan --validate`.
//!
//! In: a plan's JSON (`plan --json`: the object's source and units, the hands, the friction per
//! hand, the mass, gravity and each grasp's palm pose, DOFs and θ_ref), or an object's current
//! run in a database. Out: per grasp, hold and push verdicts with the largest displacement and
//! rotation, and the pass rates; with `--db` the verdicts are stored with the grasps.

use anyhow::{Context, bail};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use rayon::prelude::*;
use semgrasp_core::grasp::analysis::contact::plan_friction;
use semgrasp_core::grasp::hand::{Hand, builtin};
use semgrasp_core::grasp::planner::threads;
use semgrasp_core::semantics::json::PoseJson;
use semgrasp_core::semantics::{LoadOptions, Mesh, Units};
use semgrasp_store::{ObjectRecord, Store, StoredGrasp, StoredRun};
use semgrasp_validate::{HandAt, ObjectBody, Protocol, Validation, decompose_cached, validate};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Where a command's grasps come from: a plan's JSON, or a database object's current run
/// (`validate`, `export`).
#[derive(Debug, Clone, clap::Args)]
pub struct GraspSource {
    /// A plan's JSON (`semgrasp plan --json > PLAN.json`).
    #[arg(required_unless_present = "db", conflicts_with = "db")]
    pub plan: Option<PathBuf>,
    /// The database whose object's grasps to use (`validate` stores its verdicts there).
    #[arg(long, requires = "object")]
    pub db: Option<PathBuf>,
    /// With `--db`: the object.
    #[arg(long)]
    pub object: Option<String>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ValidateArgs {
    /// The plan or database object.
    #[command(flatten)]
    pub source: GraspSource,
    /// Check the first N grasps only.
    #[arg(long)]
    pub limit: Option<usize>,
    /// The push force (N; default: the object's weight).
    #[arg(long)]
    pub push_force: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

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
}

/// One grasp's verdict, as printed.
#[derive(Debug, Serialize)]
pub struct GraspCheck {
    /// Index in the plan's grasp list.
    pub grasp: usize,
    /// Hand name.
    pub hand: String,
    /// The verdicts.
    #[serde(flatten)]
    pub validation: Validation,
}

#[derive(Serialize)]
struct Report {
    plan: String,
    mass: f64,
    grasps: usize,
    hold_passed: usize,
    push_passed: usize,
    steps: u64,
    cpu_ms_per_grasp: f64,
    threads: usize,
    checks: Vec<GraspCheck>,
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

/// A pose as `plan --json` writes it and `validate` reads it back.
fn through_json(pose: &Isometry3<f64>) -> anyhow::Result<Isometry3<f64>> {
    isometry(&semgrasp_core::semantics::json::matrix(pose), "a palm pose")
}

/// `plan --validate`: the kept grasps checked exactly as `validate` would read them back from
/// the plan's JSON (the object read again by [`object_from_source`], the poses through their
/// 4×4 form).
pub(crate) fn planned(
    object: ObjectBody,
    grasps: &[semgrasp_core::grasp::planner::PlannedGrasp],
    hands: &[semgrasp_core::grasp::planner::PlanHand],
    friction: &[f64],
    gravity: &Vector3<f64>,
) -> anyhow::Result<Vec<Validation>> {
    let todo: Vec<HandAt> = grasps
        .iter()
        .map(|g| {
            Ok(HandAt {
                hand: &hands[g.hand].hand,
                palm_pose: through_json(&g.palm_pose)?,
                dofs: &g.dofs,
                theta_ref: &g.theta_ref,
                friction: friction[g.hand],
            })
        })
        .collect::<anyhow::Result<_>>()?;
    quiet_diverged_runs();
    check_all(&object, &todo, gravity, &Protocol::default())
        .into_iter()
        .map(|r| r.context("checking a grasp in the physics engine"))
        .collect()
}

/// Checks every grasp in parallel.
fn check_all(
    object: &ObjectBody,
    grasps: &[HandAt],
    gravity: &Vector3<f64>,
    protocol: &Protocol,
) -> Vec<Result<Validation, semgrasp_validate::ValidateError>> {
    grasps.par_iter().map(|at| validate(object, Some(at), gravity, protocol)).collect()
}

/// rapier can panic inside a step of a world gone non-finite; the check catches that as a
/// diverged run (`semgrasp_validate::protocol::in_step`), so its message is not printed. Every
/// other panic reaches the default hook.
fn quiet_diverged_runs() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !semgrasp_validate::protocol::in_step() {
                default(info);
            }
        }));
    });
}

/// The check's worker threads are named this, then their index.
const THREAD_PREFIX: &str = "semgrasp-validate-";

fn pool(args: &ValidateArgs) -> anyhow::Result<rayon::ThreadPool> {
    quiet_diverged_runs();
    threads::builder(args.threads, THREAD_PREFIX).build().context("starting the validation threads")
}

/// `--db`: the object's current run, its verdicts stored with its grasps.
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
        let gravity = run
            .params
            .get("gravity")
            .and_then(|g| serde_json::from_value::<[f64; 3]>(g.clone()).ok())
            .map_or(Vector3::new(0.0, 0.0, -9.81), Vector3::from);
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

fn run_db(args: &ValidateArgs, db: &std::path::Path, object: &str) -> anyhow::Result<()> {
    let mut store = Store::open(db).with_context(|| format!("database {}", db.display()))?;
    let set = StoredSet::read(&store, object)?;
    let grasps = &set.grasps[..args.limit.unwrap_or(usize::MAX).min(set.grasps.len())];
    let mut todo = Vec::new();
    for g in grasps {
        let (k, friction) = set.hand_and_friction(g)?;
        let hand = &set.hands[k].1;
        todo.push(HandAt { hand, palm_pose: g.palm_pose, dofs: &g.dofs, theta_ref: &g.theta_ref, friction });
    }
    let protocol = Protocol { push_force: args.push_force, ..Protocol::default() };
    let pool = pool(args)?;
    let results = pool.install(|| check_all(&set.body, &todo, &set.gravity, &protocol));
    let mut checks = Vec::new();
    for (g, r) in grasps.iter().zip(results) {
        let validation = r.with_context(|| format!("checking grasp {}", g.rank))?;
        store.set_validation(object, g.rank, &serde_json::to_value(&validation)?)?;
        checks.push(GraspCheck { grasp: g.rank, hand: g.hand.clone(), validation });
    }
    print(args, &format!("{}:{object}", db.display()), set.object.mass, checks, pool.current_num_threads())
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

pub fn run(args: &ValidateArgs) -> anyhow::Result<()> {
    if let Some(f) = args.push_force.filter(|f| !(f.is_finite() && *f >= 0.0)) {
        bail!("--push-force must be a non-negative force in N, not {f}");
    }
    super::check_threads("--threads", args.threads)?;
    let plan_path = match (&args.source.plan, &args.source.db, &args.source.object) {
        (_, Some(db), Some(object)) => return run_db(args, db, object),
        (Some(p), None, _) => p,
        _ => bail!("name a plan's JSON, or --db DB --object NAME"),
    };
    let name = plan_path.display().to_string();
    let (plan, object, hands) = read_plan(plan_path)?;
    let limit = args.limit.unwrap_or(usize::MAX).min(plan.grasps.len());
    let mut todo = Vec::new();
    for (i, g) in plan.grasps.iter().take(limit).enumerate() {
        let k = plan.hands.iter().position(|h| *h == g.hand).with_context(|| {
            format!("{name}: grasp {i} names hand {:?}, not one of the plan's {:?}", g.hand, plan.hands)
        })?;
        let friction =
            *plan.friction.get(k).with_context(|| format!("{name}: no friction for hand {}", g.hand))?;
        todo.push(HandAt {
            hand: &hands[k],
            palm_pose: isometry(&g.palm_pose, &format!("{name}: grasp {i}'s palm_pose"))?,
            dofs: &g.dofs,
            theta_ref: &g.theta_ref,
            friction,
        });
    }
    let protocol = Protocol { push_force: args.push_force, ..Protocol::default() };
    let gravity = Vector3::from(plan.gravity);
    let pool = pool(args)?;
    let results = pool.install(|| check_all(&object, &todo, &gravity, &protocol));
    let mut checks = Vec::new();
    for (i, r) in results.into_iter().enumerate() {
        let validation = r.with_context(|| format!("checking grasp {i}"))?;
        checks.push(GraspCheck { grasp: i, hand: plan.grasps[i].hand.clone(), validation });
    }
    print(args, &name, plan.mass, checks, pool.current_num_threads())
}

fn print(
    args: &ValidateArgs,
    name: &str,
    mass: f64,
    checks: Vec<GraspCheck>,
    threads: usize,
) -> anyhow::Result<()> {
    let steps: u64 = checks.iter().map(|c| c.validation.steps).sum();
    let cpu: f64 = checks.iter().map(|c| c.validation.cpu_seconds).sum();
    let report = Report {
        plan: name.to_string(),
        mass,
        grasps: checks.len(),
        hold_passed: checks.iter().filter(|c| c.validation.hold.passed).count(),
        push_passed: checks.iter().filter(|c| c.validation.push.passed).count(),
        steps,
        cpu_ms_per_grasp: if checks.is_empty() { 0.0 } else { cpu * 1e3 / checks.len() as f64 },
        threads,
        checks,
    };
    // A reader that stops early (`| head`) ends the report, not the command.
    let mut out = std::io::stdout().lock();
    match write_report(&mut out, args.json, &report) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing the report"),
    }
}

fn write_report(out: &mut impl std::io::Write, json: bool, report: &Report) -> std::io::Result<()> {
    if json {
        writeln!(out, "{}", serde_json::to_string_pretty(report).map_err(std::io::Error::other)?)?;
        return Ok(());
    }
    let pct = |n: usize| if report.grasps == 0 { 0.0 } else { 100.0 * n as f64 / report.grasps as f64 };
    writeln!(
        out,
        "{}: {} grasps at {:.3} kg; hold {} ({:.0} %), push {} ({:.0} %); {:.1} ms CPU per grasp",
        report.plan,
        report.grasps,
        report.mass,
        report.hold_passed,
        pct(report.hold_passed),
        report.push_passed,
        pct(report.push_passed),
        report.cpu_ms_per_grasp
    )?;
    for c in &report.checks {
        let v = &c.validation;
        writeln!(
            out,
            "  grasp {:3} {}: hold {} ({:.1} mm, {:.1}°), push {} ({:.1} mm, {:.1}°)",
            c.grasp,
            c.hand,
            if v.hold.passed { "pass" } else { "FAIL" },
            v.hold.worst.displacement * 1e3,
            v.hold.worst.rotation_deg,
            if v.push.passed { "pass" } else { "FAIL" },
            v.push.worst.displacement * 1e3,
            v.push.worst.rotation_deg
        )?;
    }
    Ok(())
}

//! `semgrasp validate PLAN.json | --db DB --object NAME [--limit N] [--threads T] [--json]`:
//! the physics check of a plan's grasps (`docs/validation.md`); also `plan --validate`.
//!
//! In: a plan's JSON (`plan --json`: the object's source and units, the hands, the friction per
//! hand, the mass, gravity and each grasp's palm pose, DOFs and θ_ref), or an object's current
//! run in a database. Out: per grasp, hold and push verdicts with the largest displacement and
//! rotation, and the pass rates; with `--db` the verdicts are stored with the grasps.

use super::grasp_sets::{StoredSet, isometry, read_plan};
use anyhow::{Context, bail};
use nalgebra::{Isometry3, Vector3};
use rayon::prelude::*;
use semgrasp_core::grasp::planner::threads;
use semgrasp_store::Store;
use semgrasp_validate::{HandAt, ObjectBody, Protocol, Validation, validate};
use serde::Serialize;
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
    /// Run every test its whole time: by default a run ends once its verdict is known (the
    /// object crossed a threshold, or everything came to rest well inside them), so the largest
    /// displacement of a failed run is where it crossed, not how far it went.
    #[arg(long)]
    pub full_runs: bool,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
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

/// A pose as `plan --json` writes it and `validate` reads it back.
fn through_json(pose: &Isometry3<f64>) -> anyhow::Result<Isometry3<f64>> {
    isometry(&semgrasp_core::semantics::json::matrix(pose), "a palm pose")
}

/// `plan --validate`: the kept grasps checked exactly as `validate` would read them back from
/// the plan's JSON (the object read again by [`object_from_source`](super::grasp_sets::object_from_source), the poses through their
/// 4×4 form).
pub(crate) fn planned(
    object: ObjectBody,
    grasps: &[semgrasp_core::grasp::planner::PlannedGrasp],
    hands: &[semgrasp_core::grasp::planner::PlanHand],
    friction: &[f64],
) -> anyhow::Result<Vec<Validation>> {
    let gravity: Vec<Vector3<f64>> = grasps.iter().map(|g| g.gravity).collect();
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
    check_all(&object, &todo, &gravity, &Protocol::default())
        .into_iter()
        .map(|r| r.context("checking a grasp in the physics engine"))
        .collect()
}

/// Checks every grasp in parallel, each under its gravity (`gravity[i]`: the one its grip holds
/// against, a resting pose's for a grasp planned for one).
fn check_all(
    object: &ObjectBody,
    grasps: &[HandAt],
    gravity: &[Vector3<f64>],
    protocol: &Protocol,
) -> Vec<Result<Validation, semgrasp_validate::ValidateError>> {
    grasps.par_iter().zip(gravity).map(|(at, g)| validate(object, Some(at), g, protocol)).collect()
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

fn protocol(args: &ValidateArgs) -> Protocol {
    let d = Protocol::default();
    Protocol {
        push_force: args.push_force,
        rest_window: if args.full_runs { None } else { d.rest_window },
        ..d
    }
}

fn pool(args: &ValidateArgs) -> anyhow::Result<rayon::ThreadPool> {
    quiet_diverged_runs();
    threads::builder(args.threads, THREAD_PREFIX).build().context("starting the validation threads")
}

/// `--db`: the object's current run, its verdicts stored with its grasps.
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
    let protocol = protocol(args);
    let pool = pool(args)?;
    let gravity: Vec<Vector3<f64>> = grasps.iter().map(|g| g.gravity(&set.gravity)).collect();
    let results = pool.install(|| check_all(&set.body, &todo, &gravity, &protocol));
    let mut checks = Vec::new();
    for (g, r) in grasps.iter().zip(results) {
        let validation = r.with_context(|| format!("checking grasp {}", g.rank))?;
        store.set_validation(object, g.rank, &serde_json::to_value(&validation)?)?;
        checks.push(GraspCheck { grasp: g.rank, hand: g.hand.clone(), validation });
    }
    print(args, &format!("{}:{object}", db.display()), set.object.mass, checks, pool.current_num_threads())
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
    let protocol = protocol(args);
    let gravity: Vec<Vector3<f64>> = plan.grasps[..limit].iter().map(|g| plan.gravity_of(g)).collect();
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

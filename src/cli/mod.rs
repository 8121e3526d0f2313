//! Command-line parsing and dispatch. Errors are printed with their full cause chain and give
//! exit code 1; warnings go to stderr.

mod analyze;
mod db;
mod db_export;
mod export;
mod grasp_sets;
mod hand;
mod inspect;
mod open;
mod plan;
mod plan_db;
mod plan_report;
mod planes;
mod query;
mod render;
mod simulate;
mod validate;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Semantic object modeling and automatic grasp planning for multi-fingered robot hands.
#[derive(Debug, Parser)]
#[command(name = "semgrasp", version, about)]
struct Cli {
    /// A folder to search for hand descriptions (the `search:` files of built-in sidecars),
    /// before those of $SEMGRASP_HANDS; may be given more than once.
    #[arg(long, global = true, value_name = "DIR")]
    hand_path: Vec<std::path::PathBuf>,
    #[command(subcommand)]
    command: Option<Command>,
}

/// The hand search path of this run (`--hand-path`, then `$SEMGRASP_HANDS`).
static HAND_PATH: std::sync::OnceLock<semgrasp_core::grasp::hand::HandPath> = std::sync::OnceLock::new();

/// The hand search path of this run.
pub(crate) fn hand_path() -> &'static semgrasp_core::grasp::hand::HandPath {
    HAND_PATH.get_or_init(semgrasp_core::grasp::hand::HandPath::from_env)
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Load an object and report its physical properties (mass properties, hull, stable
    /// planes, bounding box, middle planes).
    Inspect(inspect::InspectArgs),
    /// Evaluate a grasp given as contacts: epsilon, force closure, optimal forces.
    Analyze(analyze::AnalyzeArgs),
    /// Robot hands: list the built-in ones, show one.
    #[command(subcommand)]
    Hand(hand::HandCommand),
    /// Simulate one grasp: approach the object, close the fingers, report the contacts.
    Simulate(simulate::SimulateArgs),
    /// Plan grasps automatically: superquadric approaches, simulation, constraints, quality.
    Plan(plan::PlanArgs),
    /// The robot's question: stored grasps free in a pose among obstacles, for a task.
    Query(query::QueryArgs),
    /// The modeling app: open a scan (default: the embedded mug) in a window.
    Open(open::OpenArgs),
    /// Render an object with its annotations, planes, superquadrics and a planned grasp to PNG
    /// (offscreen; a software adapter where there is no GPU).
    Render(render::RenderArgs),
    /// The object database: add, list, show, export, remove objects.
    #[command(subcommand)]
    Db(db::DbCommand),
    /// Write grasps in the formats other tools read: a MuJoCo scene, DexGraspNet and BODex
    /// arrays, a GraspIt! world (`docs/formats.md`).
    Export(export::ExportArgs),
    /// Check a plan's grasps in a physics engine (rapier): hold under gravity, push along
    /// ±x, ±y, ±z (`docs/validation.md`).
    Validate(validate::ValidateArgs),
}

/// Loads `OBJECT` (or, when absent, the embedded default mug) with its display name.
pub(crate) fn load_object(
    path: Option<&std::path::Path>,
    opts: &semgrasp_core::semantics::LoadOptions,
) -> anyhow::Result<(semgrasp_core::semantics::ObjectModel, String)> {
    use anyhow::Context;
    Ok(match path {
        Some(p) => (
            semgrasp_core::semantics::ObjectModel::load(p, opts)
                .with_context(|| format!("loading {}", p.display()))?,
            p.display().to_string(),
        ),
        None => (
            semgrasp_core::semantics::default_object::default_model(opts)
                .context("building the default object")?,
            "default mug".into(),
        ),
    })
}

/// Parses the command line and runs it.
pub fn run() -> ExitCode {
    // A bad command line is bad input like any other: exit code 1 (clap's own is 2); help and
    // version requests print and succeed.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { ExitCode::from(1) } else { ExitCode::SUCCESS };
        }
    };
    let _ = HAND_PATH.set(semgrasp_core::grasp::hand::HandPath::with_env(cli.hand_path.clone()));
    let result = match cli.command {
        Some(Command::Inspect(args)) => inspect::run(&args),
        Some(Command::Hand(cmd)) => hand::run(&cmd),
        Some(Command::Analyze(args)) => analyze::run(&args),
        Some(Command::Simulate(args)) => simulate::run(&args),
        Some(Command::Plan(args)) => plan::run(&args),
        Some(Command::Db(cmd)) => db::run(&cmd),
        Some(Command::Query(args)) => query::run(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Open(args)) => open::run_open(&args),
        Some(Command::Validate(args)) => validate::run(&args),
        Some(Command::Export(args)) => export::run(&args),
        // The main job: the app on the embedded mug where there is a display, else the
        // headless report on the same object.
        None if semgrasp_app::shell::has_display() => {
            open::run_open(&open::OpenArgs { object: None, db: None, name: None, show: None, stand: None })
        }
        None => inspect::run(&inspect::InspectArgs::default_object()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", chain(&e));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes, `outer: cause: …`, leaving out a cause whose text the message
/// already holds (errors that name their source in their own message).
fn chain(e: &anyhow::Error) -> String {
    let mut out = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !out.contains(&c) {
            out.push_str(": ");
            out.push_str(&c);
        }
    }
    out
}

/// Checks a thread-count option ([`semgrasp_core::grasp::planner::threads::check`]).
pub(crate) fn check_threads(option: &str, value: Option<usize>) -> anyhow::Result<()> {
    Ok(semgrasp_core::grasp::planner::threads::check(option, value)?)
}

/// An `X,Y,Z` option (also given as three words) as a vector: exactly three finite numbers.
pub(crate) fn vec3(values: &[f64], option: &str) -> anyhow::Result<nalgebra::Vector3<f64>> {
    match values {
        [x, y, z] if values.iter().all(|v| v.is_finite()) => Ok(nalgebra::Vector3::new(*x, *y, *z)),
        [_, _, _] => anyhow::bail!("{option} needs finite numbers, not {values:?}"),
        _ => anyhow::bail!("{option} needs 3 numbers X,Y,Z, not {}", values.len()),
    }
}

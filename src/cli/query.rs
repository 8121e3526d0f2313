//! `semgrasp query --db DB --object NAME --pose POSE --scene SCENE.json [--task TAG]
//! [--tasks FILE] [--avoid-tags T,...] [--hand H] [--side S] [--limit K] [--place POSE2]
//! [--regrasp K,L] [--no-table] [--explain] [--json]`: the robot's run-time question.
//!
//! In: the database, the object's pose in the world (a resting pose brings its table), world
//! obstacles, the task (from the database's `tasks` or a task file). Out: the stored grasps
//! whose approach, closing and grasp stay clear of the obstacles (and of the primitives the task
//! avoids, touching those it touches) and whose grip holds under world gravity, best first, with
//! world-frame palm poses, forces, torques and θ_ref; with `--explain`, why the others were not.

use anyhow::{Context, bail};
use semgrasp_core::grasp::query::Reason;
use semgrasp_core::grasp::query::tasks::Task;
use semgrasp_core::grasp::sim::Obstacle;
use semgrasp_store::Store;
use semgrasp_store::ask::{self, Ask};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct QueryArgs {
    /// The database file.
    #[arg(long)]
    pub db: PathBuf,
    /// The object's name.
    #[arg(long)]
    pub object: String,
    /// `stable:K[:YAW]@X,Y,Z` (resting on plane K on a table at height Z) or a row-major 4×4
    /// JSON matrix (object → world).
    #[arg(long)]
    pub pose: String,
    /// World obstacles, `{"obstacles": [{"name", "shape", "pose"}]}`.
    #[arg(long)]
    pub scene: PathBuf,
    /// A task from the database's `tasks` (or `--tasks`): by default `pour` avoids `opening`,
    /// `handover` avoids `handle`, `place` avoids `fragile`.
    #[arg(long)]
    pub task: Option<String>,
    /// A task file, `{"tasks": [{"name", "avoid": [tags], "touch": [tags]}]}`, used instead of
    /// the database's tasks.
    #[arg(long)]
    pub tasks: Option<PathBuf>,
    /// More primitive tags to avoid.
    #[arg(long, value_delimiter = ',')]
    pub avoid_tags: Vec<String>,
    /// Only this hand.
    #[arg(long)]
    pub hand: Option<String>,
    /// Only this side (`left`, `right`, `none`).
    #[arg(long)]
    pub side: Option<semgrasp_core::grasp::hand::Side>,
    /// Answers at most.
    #[arg(long, default_value_t = 10)]
    pub limit: usize,
    /// Only grasps whose physics check (`semgrasp validate --db`) passed hold and push.
    #[arg(long)]
    pub validated: bool,
    /// Also free when the object is put down here (same forms as `--pose`).
    #[arg(long)]
    pub place: Option<String>,
    /// Only grasps valid on both stable planes K and L, `K,L`.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub regrasp: Option<Vec<usize>>,
    /// No table under a `stable:` pose (the object held up, or the table already in the scene).
    #[arg(long)]
    pub no_table: bool,
    /// Say why each grasp not answered was turned down (every grasp is checked).
    #[arg(long)]
    pub explain: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Reads and checks a task file.
pub fn load_tasks(path: &std::path::Path) -> anyhow::Result<Vec<Task>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the task file", path.display()))?;
    ask::tasks(&text).with_context(|| path.display().to_string())
}

pub fn run(args: &QueryArgs) -> anyhow::Result<()> {
    let store = Store::open_read_only(&args.db).with_context(|| format!("database {}", args.db.display()))?;
    let regrasp = match args.regrasp.as_deref() {
        None => None,
        Some(&[k, l]) => Some([k, l]),
        Some(other) => bail!("--regrasp needs two stable planes K,L, not {}", other.len()),
    };
    let q = Ask {
        object: args.object.clone(),
        pose: args.pose.clone(),
        obstacles: read_scene(&args.scene)?,
        task: args.task.clone(),
        tasks: args.tasks.as_deref().map(load_tasks).transpose()?,
        avoid_tags: args.avoid_tags.clone(),
        hand: args.hand.clone(),
        side: args.side,
        limit: args.limit,
        validated: args.validated,
        place: args.place.clone(),
        regrasp,
        no_table: args.no_table,
        explain: args.explain,
    };
    let asked = ask::ask(&store, &q)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&asked.to_json(args.explain)?)?);
        return Ok(());
    }
    let (o, grasps, result) = (&asked.object, &asked.grasps, &asked.result);
    println!("{}: {} of {} stored grasps answer", o.name, result.answers.len(), grasps.len());
    for a in &result.answers {
        let g = &grasps[a.rank];
        println!("  rank {} {} {} epsilon {:.4}", a.rank, g.hand, g.preshape, g.epsilon);
    }
    if args.explain {
        println!("turned down: {}", result.rejected.len());
        for r in &result.rejected {
            println!("  rank {}: {}", r.rank, describe(&r.reason));
        }
    }
    Ok(())
}

/// A reason in words.
fn describe(r: &Reason) -> String {
    match r {
        Reason::Filter { filter } => format!("filtered out ({filter})"),
        Reason::NoHand => "its hand is not in the database".into(),
        Reason::Touch { tag } => format!("no contact on a primitive tagged {tag:?}"),
        Reason::Avoid { primitive, phase: None } => {
            format!("a contact lies in {primitive:?}, which the task avoids")
        }
        Reason::Avoid { primitive, phase: Some(p) } => {
            format!("{p:?} comes near {primitive:?}, which the task avoids")
        }
        Reason::Blocked { obstacle, phase } => format!("{phase:?} blocked by {obstacle:?}"),
        Reason::Place { obstacle, phase } => format!("{phase:?} at the place blocked by {obstacle:?}"),
        Reason::Limit => "clear, but --limit better grasps answered first".into(),
        Reason::Grip { error } => format!("no grip under world gravity: {error}"),
    }
}

/// The scene file's obstacles (world frame).
fn read_scene(path: &std::path::Path) -> anyhow::Result<Vec<Obstacle>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the scene", path.display()))?;
    ask::scene(&text).with_context(|| path.display().to_string())
}

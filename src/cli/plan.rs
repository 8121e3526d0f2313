//! `semgrasp plan [OBJECT] [--hand sah] [--side right|left|both] [--annotations F]
//! [--stable-planes] [--bimanual] ... [--json]`: the automatic planner on one object.
//!
//! In: an object file (or the embedded default mug), a hand family or hand, planner options.
//! Out: a summary, or the JSON of `docs/cli.md` (counts, timings, rejections and every kept
//! grasp with its contacts, quality, forces, torques, θ_ref, stable planes, regrasp and
//! bimanual partners). A progress bar on a terminal, none with `--json` or off a terminal.

use super::plan_report::{hand_file, report};
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use semgrasp_core::grasp::hand::{Hand, Side, builtin};
use semgrasp_core::grasp::planner::{
    CancelToken, PlanEvent, PlanHand, PlanObject, PlanOptions, Problem, Rank, plan, threads,
};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::annotation::{self, Annotation};
use semgrasp_core::semantics::manual_plane;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SideArg {
    Right,
    Left,
    Both,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RankArg {
    Epsilon,
    Disturbance,
}

#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    /// The object's mesh file; the embedded default mug if absent.
    pub object: Option<PathBuf>,
    /// A hand family (`sah` → `sah_right`, `sah_left`), a built-in hand, or a hand file.
    #[arg(long, default_value = "sah")]
    pub hand: String,
    /// Which hands of the family.
    #[arg(long, value_enum, default_value = "right")]
    pub side: SideArg,
    /// The teacher's primitives (`docs/cli.md`).
    #[arg(long)]
    pub annotations: Option<PathBuf>,
    /// Record the stable planes (tables) each grasp is feasible on, and regrasp pairs.
    #[arg(long)]
    pub stable_planes: bool,
    /// Bimanual: a middle plane is an obstacle, left hands on one side, right on the other
    /// (implies `--side both`).
    #[arg(long)]
    pub bimanual: bool,
    /// The middle plane for `--bimanual` (0: across the longest axis).
    #[arg(long, default_value_t = 0)]
    pub middle_plane: usize,
    /// Grasps kept per hand (and side) at most.
    #[arg(long, default_value_t = PlanOptions::default().max_grasps)]
    pub max_grasps: usize,
    /// Candidates per hand (and side).
    #[arg(long, default_value_t = PlanOptions::default().candidates)]
    pub candidates: usize,
    /// Preshapes to try (default: all of the hand's).
    #[arg(long, value_delimiter = ',')]
    pub preshapes: Vec<String>,
    /// Roll angles per start point.
    #[arg(long, default_value_t = PlanOptions::default().rolls)]
    pub rolls: usize,
    /// Palm-centre distance (m) from the superquadric surface at the start.
    #[arg(long, default_value_t = PlanOptions::default().standoff)]
    pub standoff: f64,
    /// Friction coefficient (default: from the hand's and object's materials).
    #[arg(long)]
    pub friction: Option<f64>,
    /// Grasps with epsilon at or below this are dropped.
    #[arg(long, default_value_t = PlanOptions::default().min_epsilon)]
    pub min_epsilon: f64,
    /// Object mass (kg; default: the object model's).
    #[arg(long)]
    pub mass: Option<f64>,
    /// What the object is made of, from the material table (docs/conventions.md, "Mass"): its
    /// friction and how its mass is spread (default: the file's, else filled). With --db, the
    /// object's `db add --material`.
    #[arg(long)]
    pub material: Option<String>,
    /// Disturbance force (N) each grasp's commanded forces must resist in any direction on top
    /// of the weight, and with the weight removed (default: the weight, m·|g|).
    #[arg(long)]
    pub disturbance: Option<f64>,
    /// The commanded forces stay inside friction cones narrowed by this fraction.
    #[arg(long, default_value_t = PlanOptions::default().cone_margin)]
    pub cone_margin: f64,
    /// Grasps whose commanded forces are planned for less than this fraction of the
    /// disturbance set are dropped (`disturbance_below_minimum`; 0 keeps every grip).
    #[arg(long, default_value_t = PlanOptions::default().min_planned)]
    pub min_planned: f64,
    /// What ranks the kept grasps: epsilon, or the disturbance resisted under θ_ref.
    #[arg(long, value_enum, default_value = "epsilon")]
    pub rank: RankArg,
    /// Gravity (m/s², object frame), `X,Y,Z`.
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
    pub gravity: Option<Vec<f64>>,
    /// Seed of the candidate sampling.
    #[arg(long, default_value_t = PlanOptions::default().seed)]
    pub seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Check every kept grasp in the physics engine (`semgrasp validate`'s hold and push).
    #[arg(long)]
    pub validate: bool,
    /// Batch mode: plan objects of this database and store their grasps.
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// With `--db`: the object to plan.
    #[arg(long = "object", conflicts_with = "all")]
    pub object_name: Option<String>,
    /// With `--db`: plan every object.
    #[arg(long)]
    pub all: bool,
    /// Worker threads (same as `--threads`).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// The hands for a family name and side ([`builtin::family`]).
fn hands(name: &str, side: SideArg) -> anyhow::Result<Vec<Hand>> {
    let sides: &[Side] = match side {
        SideArg::Right => &[Side::Right],
        SideArg::Left => &[Side::Left],
        SideArg::Both => &[Side::Left, Side::Right],
    };
    Ok(builtin::family(name, sides, super::hand_path())?)
}

/// Checks `--threads` / `--jobs` (see [`super::check_threads`]).
fn check_threads(args: &PlanArgs) -> anyhow::Result<()> {
    super::check_threads("--threads", args.threads)?;
    super::check_threads("--jobs", args.jobs)
}

pub fn run(args: &PlanArgs) -> anyhow::Result<()> {
    check_threads(args)?;
    if args.db.is_none() && (args.object_name.is_some() || args.all) {
        bail!(
            "--object NAME and --all choose objects of a database: add --db DB (or give a mesh file as the argument, without --object)"
        );
    }
    if let Some(db) = &args.db {
        if args.object.is_some() {
            bail!("with --db, name the object with --object NAME (or --all), not a mesh file");
        }
        if args.material.is_some() {
            bail!("with --db, the object's material is the one `db add --material` stored");
        }
        let side = if args.bimanual { SideArg::Both } else { args.side };
        let mut a = PlanArgs { threads: args.threads.or(args.jobs), ..args.clone() };
        a.side = side;
        return super::plan_db::run(db, &a, hands(&args.hand, side)?, options(&a)?);
    }
    let material = args
        .material
        .as_deref()
        .map(semgrasp_core::semantics::material::material)
        .transpose()
        .context("--material")?;
    let load = LoadOptions { decode_texture: false, mass: args.mass, material, ..Default::default() };
    let (model, object) = super::load_object(args.object.as_deref(), &load)?;
    let file = match &args.annotations {
        Some(p) => {
            let mut f = annotation::load(p)?;
            f.planes = super::planes::checked(&f.planes, &model, p)?;
            f
        }
        None => annotation::AnnotationFile::default(),
    };
    let side = if args.bimanual { SideArg::Both } else { args.side };
    let hands: Vec<PlanHand> =
        hands(&args.hand, side)?.into_iter().map(PlanHand::new).collect::<Result<_, _>>()?;
    let opts = options(args)?;
    let pool = threads::builder(args.threads.or(args.jobs), threads::PLANNER_THREADS);
    run_single(args, model, object, file, hands, opts, pool)
}

/// The planner options of the command line.
fn options(args: &PlanArgs) -> anyhow::Result<PlanOptions> {
    let gravity = match &args.gravity {
        Some(g) => super::vec3(g, "--gravity")?,
        None => PlanOptions::default().gravity,
    };
    Ok(PlanOptions {
        candidates: args.candidates,
        preshapes: args.preshapes.clone(),
        rolls: args.rolls,
        standoff: args.standoff,
        max_grasps: args.max_grasps,
        min_epsilon: args.min_epsilon,
        friction: args.friction,
        mass: args.mass,
        disturbance: args.disturbance,
        cone_margin: args.cone_margin,
        min_planned: args.min_planned,
        rank: match args.rank {
            RankArg::Epsilon => Rank::Epsilon,
            RankArg::Disturbance => Rank::Disturbance,
        },
        gravity,
        seed: args.seed,
        stable_planes: args.stable_planes,
        bimanual: args.bimanual.then_some(args.middle_plane),
        ..Default::default()
    })
}

fn run_single(
    args: &PlanArgs,
    model: ObjectModel,
    object: String,
    file: annotation::AnnotationFile,
    hands: Vec<PlanHand>,
    opts: PlanOptions,
    pool: rayon::ThreadPoolBuilder,
) -> anyhow::Result<()> {
    let annotations: Vec<Annotation> = file.primitives;
    let pool = pool.build().context("starting the planner threads")?;
    let bar = (!args.json && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} candidates, {msg} [{elapsed} < {eta}]")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    });
    let (result, plan_object) = pool.install(|| -> anyhow::Result<_> {
        let po = PlanObject::new(&object, &model, &DecomposeOptions::default())
            .with_context(|| format!("preparing {object}"))?;
        let po = if file.planes.is_empty() {
            po
        } else {
            let planes = manual_plane::effective(&model.properties.stable_planes, &file.planes)?;
            po.with_stable_planes(planes)
        };
        let problem =
            Problem { object: &po, hands: &hands, annotations: &annotations, options: opts.clone() };
        let r = plan(&problem, &CancelToken::new(), |e| {
            if let (Some(b), PlanEvent::Progress { done, total, force_closure }) = (&bar, &e) {
                b.set_length(*total as u64);
                b.set_position(*done as u64);
                b.set_message(format!("{force_closure} force closure"));
            }
        })?;
        Ok((r, po))
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mass = args.mass.unwrap_or(model.properties.mass);
    let mut r = pool
        .install(|| report(&object, &model, &hands, &result, &opts, mass, plan_object.decomposition.seconds));
    if let Some(path) = hand_file(&args.hand) {
        r.hand_sources = vec![path; hands.len()];
    }
    r.stable_planes = plan_object
        .stable_planes
        .iter()
        .enumerate()
        .map(|(k, s)| super::planes::PlaneJson::new(s, &file.planes, &model.properties.stable_planes, k))
        .collect();
    if args.validate {
        let checks = pool.install(|| {
            super::validate::planned(
                super::grasp_sets::object_from_source(&r.source, r.units, mass, r.material.as_deref())?,
                &result.grasps,
                &hands,
                &result.friction,
            )
        })?;
        for (g, c) in r.grasps.iter_mut().zip(checks) {
            g.validation = Some(c);
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!(
        "{}: {} candidates in {:.2} s on {} threads ({:.2} ms each), {} force closure, {} kept",
        r.object,
        r.candidates,
        r.seconds,
        r.threads,
        r.stats.per_candidate_ms,
        r.force_closure,
        r.grasps.len()
    );
    println!(
        "  {} superquadrics, {:.2} iterations per query, {}",
        r.stats.superquadrics,
        r.stats.ca_iterations_mean,
        match r.stats.first_grasp_seconds {
            Some(t) => format!("first grasp after {t:.2} s"),
            None => "no grasp found".into(),
        }
    );
    for (why, n) in &r.stats.rejections {
        println!("  rejected {n}: {why}");
    }
    for p in &r.stats.per_plane {
        println!(
            "  stable plane {} at roll {:.0}°: {} candidates, {} force closure, {} kept",
            p.plane, p.roll_deg, p.candidates, p.force_closure, p.kept
        );
    }
    for g in r.grasps.iter().take(5) {
        println!(
            "  {} {} {}: epsilon {:.4}, {} contacts",
            g.hand,
            g.side,
            g.preshape,
            g.epsilon,
            g.contacts.len()
        );
    }
    Ok(())
}

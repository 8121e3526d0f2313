//! `semgrasp simulate [OBJECT] [--hand NAME] [--preshape NAME] [--palm POSE] [--approach X,Y,Z]
//! [--threshold M] [--json]`: one grasp candidate, approached and closed.
//!
//! In: an object file (or none: the embedded default mug), a hand (built-in name or sidecar
//! path), a preshape, the palm pose in the object frame (`{"translation": [...], "rotation":
//! [w, x, y, z]}`; default: the hand's approach direction along +x, the palm centre 5 cm
//! outside the object's bounding sphere, on the line through its centre). Out: the contacts (points, normals into the
//! object, links, fingers, gaps), obstacle and finger contacts, final DOFs and palm pose, a
//! failure reason and the counts, as a summary or the JSON of `docs/cli.md`.

use super::hand::matrix;
use anyhow::{Context, bail};
use nalgebra::Isometry3;
use semgrasp_core::grasp::hand::{Hand, builtin};
use semgrasp_core::grasp::sim::{
    GraspStart, HandBody, ObjectShape, Scene, SimOptions, SimulatedGrasp, default_dofs, default_palm_pose,
    simulate,
};
use semgrasp_core::semantics::LoadOptions;
use semgrasp_core::semantics::json::{ContactJson, PoseJson};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The object's mesh file; the embedded default mug if absent.
    pub object: Option<PathBuf>,
    /// A built-in hand (`semgrasp hand list`) or a sidecar file.
    #[arg(long, default_value = "sah_right")]
    pub hand: String,
    /// The preshape (default: `power` if the hand has one, else its first, else all zeros).
    #[arg(long)]
    pub preshape: Option<String>,
    /// The palm pose in the object frame, JSON `{"translation": [x,y,z], "rotation": [w,x,y,z]}`.
    #[arg(long)]
    pub palm: Option<String>,
    /// Approach direction in the object frame, `X,Y,Z` (default: the hand's, through the palm
    /// pose).
    #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
    pub approach: Option<Vec<f64>>,
    /// Contact threshold in metres.
    #[arg(long, default_value_t = SimOptions::default().threshold)]
    pub threshold: f64,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// A simulated contact: the contact of every JSON output, with its finger and gap.
#[derive(Serialize)]
struct SimContactJson {
    #[serde(flatten)]
    contact: ContactJson,
    finger: Option<String>,
    distance: f64,
}

#[derive(Serialize)]
struct Report {
    hand: String,
    object: String,
    palm_pose: [[f64; 4]; 4],
    dofs: Vec<f64>,
    contacts: Vec<SimContactJson>,
    obstacle_contacts: Vec<String>,
    finger_contacts: Vec<[String; 2]>,
    failure: Option<String>,
    toc_queries: u32,
    iterations: u32,
    iterations_per_query: f64,
    distance_queries: u32,
    backoff: f64,
    began_behind: f64,
    seconds: f64,
}

fn palm_pose(args: &SimulateArgs, hand: &Hand, object: &ObjectShape) -> anyhow::Result<Isometry3<f64>> {
    if let Some(text) = &args.palm {
        let p: PoseJson = serde_json::from_str(text).context("--palm is not a pose")?;
        return p.to_isometry().context("--palm");
    }
    Ok(default_palm_pose(hand, object))
}

fn report(hand: &Hand, object: &str, g: &SimulatedGrasp) -> Report {
    let name = |l: usize| hand.links[l].name.clone();
    Report {
        hand: hand.name.clone(),
        object: object.to_string(),
        palm_pose: matrix(&g.palm_pose),
        dofs: g.dofs.clone(),
        contacts: g
            .contacts
            .iter()
            .map(|c| SimContactJson {
                contact: ContactJson::new(&c.point, &c.normal, &name(c.link)),
                finger: c.finger.map(|f| hand.fingers[f].name.clone()),
                distance: c.distance,
            })
            .collect(),
        obstacle_contacts: g.obstacle_contacts.iter().map(|o| name(o.link)).collect(),
        finger_contacts: g.finger_contacts.iter().map(|&(a, b)| [name(a), name(b)]).collect(),
        failure: g.failure.as_ref().map(ToString::to_string),
        toc_queries: g.stats.toc_queries,
        iterations: g.stats.iterations,
        iterations_per_query: g.stats.iterations_per_query(),
        distance_queries: g.stats.distance_queries,
        backoff: g.stats.backoff,
        began_behind: g.stats.began_behind,
        seconds: g.stats.elapsed.as_secs_f64(),
    }
}

pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    if !(args.threshold.is_finite() && args.threshold > 0.0) {
        bail!("--threshold must be a positive length in metres, not {}", args.threshold);
    }
    let opts = LoadOptions { decode_texture: false, ..Default::default() };
    let (model, object) = super::load_object(args.object.as_deref(), &opts)?;
    let hand = builtin::load_in(&args.hand, &Default::default(), super::hand_path())
        .with_context(|| format!("loading hand {}", args.hand))?;
    let dofs = match &args.preshape {
        Some(n) => hand
            .preshape(n)
            .with_context(|| format!("hand {} has no preshape {n:?}", hand.name))?
            .dofs
            .clone(),
        None => default_dofs(&hand),
    };
    let shape = ObjectShape::new(&model.mesh).with_context(|| format!("object {object}"))?;
    let palm = palm_pose(args, &hand, &shape)?;
    let body = HandBody::new(&hand)?;
    let scene = Scene::new(shape);
    let approach = args.approach.as_ref().map(|v| super::vec3(v, "--approach")).transpose()?;
    let start = GraspStart { palm_pose: palm, dofs, approach, spin: None, depth: None };
    let sim = SimOptions { threshold: args.threshold, ..Default::default() };
    let g = simulate(&hand, &body, &scene, &start, &sim)?;
    let r = report(&hand, &object, &g);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    match &r.failure {
        Some(f) => println!("{} on {}: rejected: {f}", r.hand, r.object),
        None => {
            let mut fingers: Vec<&str> = r.contacts.iter().filter_map(|c| c.finger.as_deref()).collect();
            fingers.dedup();
            fingers.sort_unstable();
            fingers.dedup();
            println!(
                "{} on {}: {} contacts, fingers {}",
                r.hand,
                r.object,
                r.contacts.len(),
                fingers.join(", ")
            );
        }
    }
    println!(
        "{} queries, {:.2} iterations per query, {} distance queries, {:.2} ms",
        r.toc_queries,
        r.iterations_per_query,
        r.distance_queries,
        r.seconds * 1e3
    );
    Ok(())
}

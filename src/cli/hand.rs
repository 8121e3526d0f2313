//! `semgrasp hand list [--json]`, `semgrasp hand show NAME|PATH [--preshape P] [--json]` and
//! `semgrasp hand init URDF [--out SIDECAR] [--force]`.
//!
//! In: built-in hand names or a sidecar/URDF/GraspIt! path. Out: a listing, or the hand's DOFs
//! (limits, couplings), links and preshapes, with `--json` each link's pose relative to the
//! root link for the chosen preshape, and for a bare URDF how each value was derived; or the
//! derived sidecar of a URDF written for the user to edit (`docs/cli.md`).

use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::urdf::UrdfOptions;
use semgrasp_core::grasp::hand::{Hand, JointKind, builtin};
use serde::Serialize;

#[derive(Debug, clap::Subcommand)]
pub enum HandCommand {
    /// List the built-in hands.
    List {
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Show a hand: DOFs, couplings, links, preshapes, and link poses for a preshape.
    Show {
        /// A built-in name (see `hand list`) or a sidecar .json, .urdf or GraspIt! .xml path.
        hand: String,
        /// The preshape whose link poses to report (default: `open`, else all DOFs at 0).
        #[arg(long)]
        preshape: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write the sidecar semgrasp derives for a bare URDF (fingers, palm, closing directions,
    /// stiffness, preshapes), for you to edit.
    Init {
        /// The URDF.
        urdf: std::path::PathBuf,
        /// Where to write the sidecar (default: beside the URDF, its name with `.json`).
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Replace an existing file.
        #[arg(long)]
        force: bool,
    },
}

#[derive(Serialize)]
struct ListEntry {
    name: String,
    side: &'static str,
    dofs: usize,
    source: String,
}

/// A built-in hand whose description is not on the search path, and why.
#[derive(Serialize)]
struct MissingEntry {
    name: String,
    reason: String,
}

#[derive(Serialize)]
struct DofJson<'a> {
    name: &'a str,
    lower: f64,
    upper: f64,
    closing_velocity: f64,
    stiffness: f64,
    effort: Option<f64>,
}

#[derive(Serialize)]
struct JointJson {
    name: String,
    kind: JointKind,
    parent: String,
    child: String,
    /// `[[dof name, multiplier], ...]`
    coupling: Vec<(String, f64)>,
    offset: f64,
}

#[derive(Serialize)]
struct LinkJson {
    name: String,
    pose: [[f64; 4]; 4],
}

#[derive(Serialize)]
struct FingerJson {
    name: String,
    tip_link: String,
    tip: [f64; 3],
    tip_pose: [[f64; 4]; 4],
}

#[derive(Serialize)]
struct ShowJson<'a> {
    name: &'a str,
    side: &'static str,
    source: String,
    root: &'a str,
    preshape: String,
    dof_values: Vec<f64>,
    dofs: Vec<DofJson<'a>>,
    joints: Vec<JointJson>,
    links: Vec<LinkJson>,
    fingers: Vec<FingerJson>,
    palm_pose: [[f64; 4]; 4],
    approach: [f64; 3],
    preshapes: Vec<&'a semgrasp_core::grasp::hand::Preshape>,
    #[serde(skip_serializing_if = "<[String]>::is_empty")]
    derived: &'a [String],
}

pub(crate) use semgrasp_core::semantics::json::matrix;

fn show_json(hand: &Hand, preshape: &str, q: &[f64]) -> anyhow::Result<String> {
    let poses = link_poses(hand, q);
    let report = ShowJson {
        name: &hand.name,
        side: hand.side.name(),
        source: hand.source.display().to_string(),
        root: &hand.links[hand.root].name,
        preshape: preshape.to_string(),
        dof_values: q.to_vec(),
        dofs: hand
            .dofs
            .iter()
            .map(|d| DofJson {
                name: &d.name,
                lower: d.lower,
                upper: d.upper,
                closing_velocity: d.closing_velocity,
                stiffness: d.stiffness,
                effort: d.effort,
            })
            .collect(),
        joints: hand
            .joints
            .iter()
            .map(|j| JointJson {
                name: j.name.clone(),
                kind: j.kind,
                parent: hand.links[j.parent].name.clone(),
                child: hand.links[j.child].name.clone(),
                coupling: j.coupling.terms.iter().map(|&(k, m)| (hand.dofs[k].name.clone(), m)).collect(),
                offset: j.coupling.offset,
            })
            .collect(),
        links: hand
            .links
            .iter()
            .zip(&poses)
            .map(|(l, p)| LinkJson { name: l.name.clone(), pose: matrix(p) })
            .collect(),
        fingers: hand
            .fingers
            .iter()
            .map(|f| {
                let tip = poses[f.tip_link] * nalgebra::Translation3::new(f.tip[0], f.tip[1], f.tip[2]);
                FingerJson {
                    name: f.name.clone(),
                    tip_link: hand.links[f.tip_link].name.clone(),
                    tip: f.tip,
                    tip_pose: matrix(&tip),
                }
            })
            .collect(),
        palm_pose: matrix(&hand.palm),
        approach: [hand.approach.x, hand.approach.y, hand.approach.z],
        preshapes: hand.preshapes.iter().collect(),
        derived: &hand.derived,
    };
    Ok(serde_json::to_string_pretty(&report)?)
}

fn show_text(hand: &Hand, preshape: &str, q: &[f64]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{} ({}), from {}", hand.name, hand.side.name(), hand.source.display());
    let _ = writeln!(
        s,
        "  {} links, {} joints ({} movable), {} actuated DOFs",
        hand.links.len(),
        hand.joints.len(),
        hand.movable_joints(),
        hand.dofs.len()
    );
    let _ = writeln!(s, "  DOFs:");
    for d in &hand.dofs {
        let _ = writeln!(
            s,
            "    {:32} [{:+.4}, {:+.4}]  closing {:+.2}  K {}",
            d.name, d.lower, d.upper, d.closing_velocity, d.stiffness
        );
    }
    let _ = writeln!(s, "  coupled joints:");
    for j in &hand.joints {
        let plain = j.coupling.terms.len() == 1
            && j.coupling.terms[0].1 == 1.0
            && j.coupling.offset == 0.0
            && hand.dofs[j.coupling.terms[0].0].name == j.name;
        if j.kind == JointKind::Fixed || plain {
            continue;
        }
        let terms: Vec<String> =
            j.coupling.terms.iter().map(|&(k, m)| format!("{m} × {}", hand.dofs[k].name)).collect();
        let _ = writeln!(
            s,
            "    {:32} = {}{}",
            j.name,
            if terms.is_empty() { "held".into() } else { terms.join(" + ") },
            if j.coupling.offset != 0.0 { format!(" {:+}", j.coupling.offset) } else { String::new() }
        );
    }
    let _ = writeln!(
        s,
        "  fingers: {}",
        hand.fingers.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(
        s,
        "  preshapes: {}",
        hand.preshapes.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
    );
    let poses = link_poses(hand, q);
    let _ = writeln!(s, "  fingertips in preshape {preshape:?} (root frame, m):");
    for f in &hand.fingers {
        let p = poses[f.tip_link] * nalgebra::Point3::from(f.tip);
        let _ = writeln!(s, "    {:10} ({:+.4}, {:+.4}, {:+.4})", f.name, p.x, p.y, p.z);
    }
    s
}

pub fn run(cmd: &HandCommand) -> anyhow::Result<()> {
    match cmd {
        HandCommand::List { json } => {
            let search = super::hand_path();
            let mut entries = Vec::new();
            let mut missing = Vec::new();
            for a in builtin::available(search)? {
                match a.hand {
                    Ok(hand) => entries.push(ListEntry {
                        name: a.name,
                        side: hand.side.name(),
                        dofs: hand.dofs.len(),
                        source: hand.source.display().to_string(),
                    }),
                    Err(e) => missing.push(MissingEntry { name: a.name, reason: format!("{e:#}") }),
                }
            }
            if *json {
                let v = serde_json::json!({
                    "hands": entries,
                    "unavailable": missing,
                    "search_path": search.dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>(),
                });
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                for e in &entries {
                    println!("{:20} {:6} {:3} DOFs  {}", e.name, e.side, e.dofs, e.source);
                }
                if !missing.is_empty() {
                    println!(
                        "\n{} more built-in hands need their descriptions on the hand search path ({}):",
                        missing.len(),
                        search.describe()
                    );
                    for m in &missing {
                        println!("  {:20} {}", m.name, m.reason);
                    }
                }
            }
        }
        HandCommand::Show { hand, preshape, json } => {
            let h = builtin::load_in(hand, &UrdfOptions::default(), super::hand_path())?;
            let (name, q) = match preshape {
                Some(p) => {
                    let found = h.preshape(p).ok_or_else(|| {
                        anyhow::anyhow!(
                            "hand {} has no preshape {p:?} (it has: {})",
                            h.name,
                            h.preshapes.iter().map(|x| x.name.as_str()).collect::<Vec<_>>().join(", ")
                        )
                    })?;
                    (p.clone(), found.dofs.clone())
                }
                None => match h.preshape("open") {
                    Some(o) => ("open".to_string(), o.dofs.clone()),
                    None => {
                        ("zero".to_string(), h.dofs.iter().map(|d| 0.0f64.clamp(d.lower, d.upper)).collect())
                    }
                },
            };
            if *json {
                println!("{}", show_json(&h, &name, &q)?);
            } else {
                print!("{}", show_text(&h, &name, &q));
                if !h.derived.is_empty() {
                    println!(
                        "  derived from the kinematics (no sidecar; `semgrasp hand init` writes one to edit):"
                    );
                    for n in &h.derived {
                        println!("    {n}");
                    }
                }
            }
        }
        HandCommand::Init { urdf, out, force } => init(urdf, out.as_deref(), *force)?,
    }
    Ok(())
}

/// `hand init`: the derived sidecar of a bare URDF, written where asked (never over a file
/// unless `force`) and loaded back to check it.
fn init(urdf: &std::path::Path, out: Option<&std::path::Path>, force: bool) -> anyhow::Result<()> {
    use anyhow::Context;
    use semgrasp_core::grasp::hand::{derive, sidecar, urdf as urdf_file};
    if urdf.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("urdf") {
        anyhow::bail!("{}: hand init reads a .urdf file", urdf.display());
    }
    let out = out.map_or_else(|| urdf.with_extension("json"), std::path::Path::to_path_buf);
    if out.exists() && !force {
        anyhow::bail!("{}: already exists; give --force to replace it, or --out another file", out.display());
    }
    let bare = urdf_file::load(urdf, &UrdfOptions::default())?;
    let absolute = std::fs::canonicalize(urdf).with_context(|| format!("{}", urdf.display()))?;
    let out_dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let beside = std::fs::canonicalize(out_dir).ok() == absolute.parent().map(std::path::Path::to_path_buf);
    let reference = match (beside, absolute.file_name()) {
        (true, Some(name)) => name.to_string_lossy().into_owned(),
        _ => absolute.to_string_lossy().into_owned(),
    };
    let derived = derive::derive(&bare, &reference);
    let text = serde_json::to_string_pretty(&derived.sidecar)? + "\n";
    std::fs::write(&out, text).with_context(|| format!("{}: cannot write", out.display()))?;
    let hand = sidecar::load_in(&out, &UrdfOptions::default(), super::hand_path())
        .with_context(|| format!("{}: the written sidecar does not load", out.display()))?;
    println!(
        "wrote {} for hand {} ({} DOFs, {} fingers)",
        out.display(),
        hand.name,
        hand.dofs.len(),
        hand.fingers.len()
    );
    for n in &derived.notes {
        println!("  {n}");
    }
    Ok(())
}

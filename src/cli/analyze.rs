//! `semgrasp analyze FILE.json [--json]`: evaluates a grasp given as contacts.
//!
//! In: the JSON of `docs/cli.md` (centre of mass, torque radius or a mesh, friction, cone
//! edges, contact model, mass, gravity, contacts with inward normals). Out: epsilon, its
//! exact-cone upper bound, the wrench-hull volume, the force-closure verdict, the optimal
//! contact forces for the weight, and timings ([`report::analyze`]). Every bad field is an
//! error naming it.

use anyhow::Context;
use semgrasp_core::grasp::analysis::forces::Objective;
use semgrasp_core::grasp::analysis::report::{self, AnalyzeInput};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// The grasp JSON file.
    pub file: PathBuf,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.file)
        .with_context(|| format!("{}: cannot read the file", args.file.display()))?;
    let inp: AnalyzeInput = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a grasp description", args.file.display()))?;
    let file = args.file.display();
    let dir = args.file.parent().unwrap_or(std::path::Path::new("."));
    let out = report::analyze(&inp, dir).with_context(|| file.to_string())?;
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

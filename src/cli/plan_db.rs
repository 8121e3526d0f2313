//! `semgrasp plan --db DB [--object NAME | --all] [planner options] [--jobs N]`: batch
//! planning into the object database.
//!
//! In: a database, object names, planner options. Out: each object's grasp set replaced in one
//! transaction. Resumable: an object whose current run has the same fingerprint (object
//! content, annotations, options, hands, semgrasp version) is skipped, so a rerun after a kill
//! completes only the rest. A progress bar with ETA on a terminal.

use super::plan::PlanArgs;
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::planner::{CancelToken, PlanEvent, PlanHand, PlanOptions, threads};
use semgrasp_store::Store;
use semgrasp_store::batch::{Outcome, plan_stored};
use semgrasp_store::fingerprint::hand_hash;
use std::io::IsTerminal;
use std::path::Path;

/// Runs the batch.
pub fn run(db: &Path, args: &PlanArgs, hands: Vec<Hand>, opts: PlanOptions) -> anyhow::Result<()> {
    let mut store = Store::open(db).with_context(|| format!("database {}", db.display()))?;
    let names: Vec<String> = match (&args.object_name, args.all) {
        (Some(n), false) => vec![n.clone()],
        (None, true) => store.objects()?.into_iter().map(|o| o.name).collect(),
        _ => bail!("with --db, name one --object or give --all"),
    };
    let hand_hashes: Vec<String> = hands.iter().map(hand_hash).collect::<Result<_, _>>()?;
    let plan_hands: Vec<PlanHand> = hands.into_iter().map(PlanHand::new).collect::<Result<_, _>>()?;
    let pool = threads::builder(args.threads, threads::PLANNER_THREADS)
        .build()
        .context("starting the planner threads")?;
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new((names.len() * opts.candidates * plan_hands.len()) as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} candidates, {msg} [{elapsed} < {eta}]")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    });
    let (mut planned, mut skipped) = (0, 0);
    for (k, name) in names.iter().enumerate() {
        let base = (k * opts.candidates * plan_hands.len()) as u64;
        let outcome = pool.install(|| {
            plan_stored(&mut store, name, &plan_hands, &hand_hashes, &opts, &CancelToken::new(), |e| {
                if let (Some(b), PlanEvent::Progress { done, force_closure, .. }) = (&bar, &e) {
                    b.set_position(base + *done as u64);
                    b.set_message(format!("{name}: {force_closure} force closure"));
                }
            })
        })?;
        match outcome {
            Outcome::Current | Outcome::Cancelled => {
                skipped += 1;
                if let Some(b) = &bar {
                    b.set_position(base + (opts.candidates * plan_hands.len()) as u64);
                }
            }
            Outcome::Planned { grasps, candidates, seconds } => {
                planned += 1;
                if bar.is_none() {
                    eprintln!("{name}: {grasps} grasps of {candidates} candidates in {seconds:.1} s");
                }
            }
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    println!("planned {planned} objects, {skipped} already current");
    Ok(())
}

//! `semgrasp plan --db DB [--object NAME | --all] [planner options] [--jobs N]`: batch
//! planning into the object database.
//!
//! In: a database, object names, planner options. Out: each object's grasp set replaced in one
//! transaction. Resumable: an object whose current run has the same fingerprint (object
//! content, annotations, options, hands, semgrasp version) is skipped, so a rerun after a kill
//! completes only the rest. A progress bar with ETA on a terminal.

use super::plan::{PlanArgs, RestStatsJson};
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{Point3, Vector3};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::planner::rests::rests;
use semgrasp_core::grasp::planner::{
    CancelToken, PlanEvent, PlanHand, PlanObject, PlanOptions, Problem, plan,
};
use semgrasp_core::grasp::sim::ObjectShape;
use semgrasp_core::grasp::superquadric::{DecomposeOptions, decompose_mesh};
use semgrasp_core::semantics::annotation;
use semgrasp_core::semantics::obb::Plane;
use semgrasp_core::semantics::stable::StablePlane;
use semgrasp_store::fingerprint::{hand_hash, run_params, stamp};
use semgrasp_store::grasps::NewRun;
use semgrasp_store::{ObjectRecord, Store, now};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Arc;

fn p3(v: &[f64; 3]) -> Point3<f64> {
    Point3::new(v[0], v[1], v[2])
}

fn v3(v: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// The planner's view of a stored object (its stored properties, the teacher's stable planes
/// included; the decomposition is recomputed, deterministically, from the stored mesh).
fn plan_object(o: &ObjectRecord) -> anyhow::Result<PlanObject> {
    let p = &o.properties;
    let stable_planes: Vec<StablePlane> =
        o.stable_planes()?.iter().map(semgrasp_store::planes::to_stable).collect();
    let middle: Vec<Plane> =
        p.middle_planes.iter().map(|m| Plane { point: p3(&m.point), normal: v3(&m.normal) }).collect();
    let middle_planes: [Plane; 3] = middle
        .try_into()
        .map_err(|_| anyhow::anyhow!("object {}: the database holds no 3 middle planes", o.name))?;
    let shape = Arc::new(ObjectShape::new(&o.mesh).with_context(|| format!("object {}", o.name))?);
    let center_of_mass = p3(&p.center_of_mass);
    Ok(PlanObject {
        name: o.name.clone(),
        rests: rests(&shape, center_of_mass, &stable_planes),
        shape,
        decomposition: decompose_mesh(&o.mesh, &DecomposeOptions::default())
            .with_context(|| format!("object {}: superquadrics", o.name))?,
        center_of_mass,
        torque_radius: p.torque_radius,
        mass: o.mass,
        material: o.material.clone(),
        stable_planes,
        middle_planes,
    })
}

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
    let mut pool = rayon::ThreadPoolBuilder::new().thread_name(|i| format!("semgrasp-plan-{i}"));
    if let Some(t) = args.threads {
        pool = pool.num_threads(t.max(1));
    }
    let pool = pool.build().context("starting the planner threads")?;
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
        let o = store.object(name)?;
        let constraints = annotation::file_to_json(&o.annotations, &o.manual_planes);
        let params = stamp(run_params(&opts), &o.source_hash, &constraints, &hand_hashes);
        let current =
            store.grasps(name)?.is_some_and(|(r, _)| r.params["fingerprint"] == params["fingerprint"]);
        if current {
            skipped += 1;
            if let Some(b) = &bar {
                b.inc((opts.candidates * plan_hands.len()) as u64);
            }
            continue;
        }
        let po = plan_object(&o)?;
        let started = now();
        let base = (k * opts.candidates * plan_hands.len()) as u64;
        let problem =
            Problem { object: &po, hands: &plan_hands, annotations: &o.annotations, options: opts.clone() };
        let r = pool.install(|| {
            plan(&problem, &CancelToken::new(), |e| {
                if let (Some(b), PlanEvent::Progress { done, force_closure, .. }) = (&bar, &e) {
                    b.set_position(base + *done as u64);
                    b.set_message(format!("{name}: {force_closure} force closure"));
                }
            })
        })?;
        let run = NewRun {
            params,
            seed: opts.seed,
            constraints,
            started,
            seconds: r.seconds,
            candidates: r.candidates,
            force_closure: r.force_closure,
            stats: serde_json::json!({
                "per_candidate_ms": r.stats.per_candidate_ms, "toc_queries": r.stats.toc_queries,
                "ca_iterations_mean": r.stats.ca_iterations_mean, "rejections": r.stats.rejections,
                "kept": r.grasps.len(),
                "per_plane": r.stats.per_rest.iter().map(RestStatsJson::from).collect::<Vec<_>>(),
            }),
        };
        let refs: Vec<&Hand> = plan_hands.iter().map(|h| h.hand.as_ref()).collect();
        store.replace_grasps(name, &run, &refs, &r.grasps)?;
        planned += 1;
        if bar.is_none() {
            eprintln!(
                "{name}: {} grasps of {} candidates in {:.1} s",
                r.grasps.len(),
                r.candidates,
                r.seconds
            );
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    println!("planned {planned} objects, {skipped} already current");
    Ok(())
}

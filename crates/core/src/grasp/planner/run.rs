//! The planner's run: candidates in chunks, evaluated in parallel, merged in candidate order,
//! the best set streamed to the sink after every chunk.
//!
//! In: a [`Problem`], a [`CancelToken`], a sink. Out: [`PlanEvent`]s and the [`PlanResult`].
//! Determinism: every candidate's verdict depends on the candidate alone, the selection on the
//! set of verdicts (ranked by epsilon, ties by id), so the final set is the same for any thread
//! count. Cancellation is checked before every candidate and every finishing step.

use super::candidates::{Candidate, HandRun, generate, hand_runs};
use super::evaluate::{evaluate, reason};
use super::finish::finish;
use super::kept::{Accepts, gripped_best};
use super::select::Entry;
use super::{
    CancelToken, Half, PlanError, PlanEvent, PlanResult, PlanStats, PlannedGrasp, Problem, Rank, RestStats,
};
use crate::grasp::analysis::contact::plan_friction;
use crate::grasp::sim::{Obstacle, Scene};
use crate::semantics::annotation::Role;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// The static geometry of one hand run: its scene, that scene with each table, and which of
/// its obstacles stop a finger rather than reject the grasp: its resting pose's own table, its
/// half's middle plane.
struct RunScenes {
    scene: Scene,
    tables: Vec<Scene>,
    stops: Vec<usize>,
}

fn check(problem: &Problem) -> Result<(), PlanError> {
    let o = &problem.options;
    let bad = |m: String| Err(PlanError::Input(m));
    if problem.hands.is_empty() {
        return bad("no hand to plan with".into());
    }
    if o.candidates == 0 {
        return bad("--candidates must be at least 1".into());
    }
    if !(o.standoff.is_finite() && o.standoff >= 0.0) {
        return bad(format!("the standoff must be a non-negative length, not {}", o.standoff));
    }
    if o.cone_edges < 3 {
        return bad(format!("cone edges must be at least 3, not {}", o.cone_edges));
    }
    if !(o.min_epsilon.is_finite() && o.min_epsilon >= 0.0) {
        return bad(format!("the minimum epsilon must be a non-negative number, not {}", o.min_epsilon));
    }
    if o.gravity.iter().any(|g| !g.is_finite()) {
        return bad("--gravity must be finite".into());
    }
    if let Some(m) = o.mass.filter(|m| !(m.is_finite() && *m > 0.0)) {
        return bad(format!("--mass must be a positive number of kg, not {m}"));
    }
    if let Some(f) = o.friction.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return bad(format!("the friction coefficient must be positive, not {f}"));
    }
    if let Some(d) = o.disturbance.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return bad(format!("--disturbance must be a non-negative force in N, not {d}"));
    }
    if !(o.cone_margin.is_finite() && (0.0..1.0).contains(&o.cone_margin)) {
        return bad(format!("--cone-margin must be at least 0 and below 1, not {}", o.cone_margin));
    }
    if !(o.min_planned.is_finite() && (0.0..=1.0).contains(&o.min_planned)) {
        return bad(format!("--min-planned must be a fraction from 0 to 1, not {}", o.min_planned));
    }
    if let Some(i) = o.bimanual.filter(|i| *i > 2) {
        return bad(format!("middle plane {i} does not exist (0, 1 or 2)"));
    }
    Ok(())
}

fn scenes(problem: &Problem, runs: &[HandRun]) -> Result<(Vec<RunScenes>, Vec<Obstacle>), PlanError> {
    let err = |e: crate::grasp::sim::SimError| PlanError::Input(e.to_string());
    let mut base = Scene::new(problem.object.shape.clone());
    let mut must_touch = Vec::new();
    for a in problem.annotations {
        let o = Obstacle::primitive(&a.name, &a.shape, &a.pose).map_err(err)?;
        match a.role {
            Role::Obstacle => base.obstacles.push(o),
            Role::MustTouch => must_touch.push(o),
        }
    }
    let mut out = Vec::new();
    for &run in runs {
        let mut scene = base.clone();
        let mut stops = Vec::new();
        if let (Some(half), Some(i)) = (run.half, problem.options.bimanual) {
            let m = &problem.object.middle_planes[i];
            // The other half is solid.
            let n = if half == Half::Positive { -m.normal } else { m.normal };
            stops.push(scene.obstacles.len());
            scene
                .obstacles
                .push(Obstacle::half_space(&format!("middle plane {i}"), m.point, n).map_err(err)?);
        }
        // Each stable plane's table alone (the run's own table is added after).
        let mut tables = Vec::new();
        if problem.options.stable_planes {
            for (k, p) in problem.object.stable_planes.iter().enumerate() {
                let mut s = scene.clone();
                s.obstacles
                    .push(Obstacle::half_space(&format!("table {k}"), p.point, p.normal).map_err(err)?);
                tables.push(s);
            }
        }
        if let Some(r) = run.rest {
            let rest = &problem.object.rests[r];
            let name = if rest.roll == 0.0 {
                format!("table {}", rest.plane)
            } else {
                format!("table {} at {:.0}°", rest.plane, rest.roll.to_degrees())
            };
            stops.push(scene.obstacles.len());
            scene = scene.with_table(&name, rest.point, rest.normal).map_err(err)?;
        }
        out.push(RunScenes { scene, tables, stops });
    }
    Ok((out, must_touch))
}

fn frictions(problem: &Problem) -> Result<Vec<f64>, PlanError> {
    let o = &problem.options;
    problem
        .hands
        .iter()
        .map(|h| {
            plan_friction(
                o.friction,
                &h.hand.material,
                problem.object.material.as_deref(),
                &o.default_material,
            )
            .map_err(|e| PlanError::Input(format!("hand {}: {e}; give a friction coefficient", h.hand.name)))
        })
        .collect()
}

/// Plans grasps. The sink hears every change of the best set, after each chunk.
///
/// ```no_run
/// use semgrasp_core::grasp::hand::builtin;
/// use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
/// use semgrasp_core::grasp::superquadric::DecomposeOptions;
/// use semgrasp_core::semantics::default_object::default_model;
///
/// let model = default_model(&Default::default())?;
/// let object = PlanObject::new("mug", &model, &DecomposeOptions::default())?;
/// let hands = [PlanHand::new(builtin::load("sah_right", &Default::default())?)?];
/// let options = PlanOptions { candidates: 500, max_grasps: 20, ..Default::default() };
/// let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
/// let result = plan(&problem, &CancelToken::new(), |_event| {})?;
/// for g in &result.grasps {
///     println!("epsilon {:.3}, {} contacts, theta_ref {:?}", g.epsilon, g.contacts.len(), g.theta_ref);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan(
    problem: &Problem,
    cancel: &CancelToken,
    mut sink: impl FnMut(PlanEvent),
) -> Result<PlanResult, PlanError> {
    let t0 = Instant::now();
    check(problem)?;
    let opts = &problem.options;
    let mu = frictions(problem)?;
    let runs = hand_runs(problem);
    let (run_scenes, must_touch) = scenes(problem, &runs)?;
    // Candidates of all runs, interleaved (index within its run first, then run).
    let mut per_run = Vec::new();
    let mut next = 0u64;
    for &run in &runs {
        let c = generate(problem, run, next, mu[run.hand])?;
        next += c.len() as u64;
        per_run.push(c);
    }
    let mut all: Vec<(usize, usize, Candidate)> = Vec::new();
    for (r, list) in per_run.into_iter().enumerate() {
        all.extend(list.into_iter().enumerate().map(|(i, c)| (i, r, c)));
    }
    all.sort_by_key(|(i, r, _)| (*i, *r));
    let cands: Vec<(usize, Candidate)> = all.into_iter().map(|(_, r, c)| (r, c)).collect();
    let total = cands.len();

    let mut stats =
        PlanStats { superquadrics: problem.object.decomposition.parts.len(), ..Default::default() };
    if opts.stable_planes {
        stats.per_rest = problem
            .object
            .rests
            .iter()
            .map(|r| RestStats { plane: r.plane, roll: r.roll, ..Default::default() })
            .collect();
    }
    let mut cpu = 0.0;
    let mut iterations = 0u64;
    let mut grips = Accepts::default();
    let mut finished: HashMap<u64, Arc<PlannedGrasp>> = HashMap::new();
    let mut current: Vec<u64> = Vec::new();
    let mut done = 0;
    let mut cancelled = false;
    let index_of: HashMap<u64, usize> = cands.iter().enumerate().map(|(i, (_, c))| (c.id, i)).collect();
    for chunk in cands.chunks(opts.chunk.max(1)) {
        if cancel.is_cancelled() {
            cancelled = true;
            break;
        }
        let results: Vec<_> = chunk
            .par_iter()
            .map(|(r, c)| {
                if cancel.is_cancelled() {
                    return None;
                }
                let rs = &run_scenes[*r];
                Some(evaluate(problem, (&rs.scene, &rs.stops), &must_touch, mu[c.run.hand], c))
            })
            .collect();
        for ((r, c), e) in chunk.iter().zip(results) {
            let Some(e) = e else {
                cancelled = true;
                *stats.rejections.entry(reason::CANCELLED.into()).or_default() += 1;
                continue;
            };
            done += 1;
            if let Some(rs) = c.run.rest.and_then(|i| stats.per_rest.get_mut(i)) {
                rs.candidates += 1;
                rs.force_closure += usize::from(e.outcome.is_ok());
            }
            cpu += e.cpu.as_secs_f64();
            stats.toc_queries += u64::from(e.toc_queries);
            iterations += u64::from(e.iterations);
            match e.outcome {
                Ok(a) => {
                    grips.entries.push(Entry {
                        id: c.id,
                        run: c.run,
                        score: match opts.rank {
                            Rank::Epsilon => a.epsilon,
                            Rank::Disturbance => a.grip.as_ref().map_or(0.0, |g| g.resisted_force),
                        },
                        palm_pose: a.sim.palm_pose,
                        dofs: a.sim.dofs.clone(),
                    });
                    grips.accepted.insert(c.id, (*r, a));
                    if grips.entries.len() == 1 {
                        stats.first_grasp_seconds = Some(t0.elapsed().as_secs_f64());
                    }
                    if grips.entries.len() == 300 {
                        stats.grasp_300_seconds = Some(t0.elapsed().as_secs_f64());
                    }
                }
                Err(why) => stats.reject(why, c.run.rest),
            }
        }
        // The new best set, every member gripped (a grip refused drops its grasp, and the set
        // is chosen again); finish the grasps that joined it (in parallel), then report.
        let Some(kept) = gripped_best(problem, cancel, &cands, &index_of, &mu, &mut grips, &mut stats) else {
            cancelled = true;
            break;
        };
        let fresh: Vec<u64> = kept.iter().filter(|id| !finished.contains_key(id)).copied().collect();
        let made: Vec<Option<PlannedGrasp>> = fresh
            .par_iter()
            .map(|id| {
                if cancel.is_cancelled() {
                    return None;
                }
                let (r, a) = &grips.accepted[id];
                let (_, c) = &cands[index_of[id]];
                // `gripped_best` gripped every member of the set.
                let grip = a.grip.as_ref()?;
                Some(finish(problem, c, a, grip, mu[c.run.hand], &run_scenes[*r].tables))
            })
            .collect();
        if made.iter().any(Option::is_none) {
            cancelled = true;
            break;
        }
        for g in made.into_iter().flatten() {
            finished.insert(g.id, Arc::new(g));
        }
        for id in current.iter().filter(|id| !kept.contains(id)) {
            sink(PlanEvent::Removed(*id));
        }
        for id in kept.iter().filter(|id| !current.contains(id)) {
            sink(PlanEvent::Added(finished[id].clone()));
        }
        current = kept;
        sink(PlanEvent::Progress { done, total, force_closure: grips.entries.len() });
    }
    let mut grasps: Vec<PlannedGrasp> = current.iter().map(|id| (*finished[id]).clone()).collect();
    // Bimanual partners: every grasp on the other half.
    if opts.bimanual.is_some() {
        let halves: Vec<Option<Half>> = grasps.iter().map(|g| g.half).collect();
        for (i, g) in grasps.iter_mut().enumerate() {
            g.bimanual_pairs = (0..halves.len())
                .filter(|&j| j != i && halves[j].is_some() && halves[j] != halves[i])
                .collect();
        }
    }
    // With tables under the stable planes, each kept grasp's grip on every plane it is feasible
    // on, for the robot's query.
    if opts.stable_planes {
        let hands: Vec<&crate::grasp::hand::Hand> = problem.hands.iter().map(|h| h.hand.as_ref()).collect();
        let o = problem.object;
        super::plane_grips::add_plane_grips(
            &mut grasps,
            &hands,
            &o.stable_planes,
            opts.gravity.norm(),
            opts.mass.unwrap_or(o.mass),
            o.center_of_mass,
            &mu,
        );
    }
    for g in &grasps {
        let r = cands[index_of[&g.id]].1.run.rest;
        if let Some(rs) = r.and_then(|i| stats.per_rest.get_mut(i)) {
            rs.kept += 1;
        }
    }
    cpu += grips.grip_cpu;
    stats.per_candidate_ms = if done > 0 { cpu * 1e3 / done as f64 } else { 0.0 };
    stats.ca_iterations_mean =
        if stats.toc_queries > 0 { iterations as f64 / stats.toc_queries as f64 } else { 0.0 };
    Ok(PlanResult {
        candidates: done,
        force_closure: grips.entries.len(),
        seconds: t0.elapsed().as_secs_f64(),
        torque_radius: problem.object.torque_radius,
        friction: mu,
        stats,
        grasps,
        cancelled,
    })
}

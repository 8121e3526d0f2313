//! The kept set, every member gripped: grips are solved only for the grasps that rank into it.
//!
//! In: the accepted grasps so far ([`Accepts`]: selection entries, evaluations, some without a
//! grip yet), the candidates, friction per hand. Out: the kept ids, best first, each with its
//! grip; grasps whose grip is refused (`torque_limit`, `cannot_hold_weight`,
//! `disturbance_below_minimum`) are dropped from the accepted ones and counted as rejected.
//!
//! The set is the same as when every accepted grasp is gripped at once and the refused ones
//! never enter it: the selection is greedy in rank order, so a grasp it passes over (a
//! near-duplicate of a better one, or past the cap) changes nothing for the others, and
//! leaving it out, gripped or not, gives the same set. Only the grasps the selection takes
//! are gripped; one refused is dropped and the selection runs again, until every member has a
//! grip. A grasp that never ranks into the set is never gripped (its grip would not change
//! the set): on easy objects most force closures (the SAH on the tennis ball, 1,427 of 2,000
//! candidates for 300 kept).

use super::candidates::Candidate;
use super::evaluate::{Accepted, grip_of};
use super::select::{Entry, select};
use super::{CancelToken, PlanStats, Problem};
use crate::grasp::analysis::grip::Grip;
use rayon::prelude::*;
use std::collections::HashMap;
use std::time::Instant;

/// The accepted grasps of a run so far.
#[derive(Default)]
pub struct Accepts {
    /// What the selection ranks, one per accepted grasp.
    pub entries: Vec<Entry>,
    /// Each accepted grasp's hand-run index and evaluation, by candidate id.
    pub accepted: HashMap<u64, (usize, Accepted)>,
    /// CPU time (s) of the grips solved so far.
    pub grip_cpu: f64,
}

/// One grip solved: the candidate, the grip or why it has none, its CPU time (s).
type Solved = (u64, Result<Grip, &'static str>, f64);

/// The kept set (ids, best first) with every member gripped, or `None` when cancelled. The
/// grips' CPU time is added to `acc.grip_cpu`, refusals to `stats`.
pub fn gripped_best(
    problem: &Problem,
    cancel: &CancelToken,
    cands: &[(usize, Candidate)],
    index_of: &HashMap<u64, usize>,
    mu: &[f64],
    acc: &mut Accepts,
    stats: &mut PlanStats,
) -> Option<Vec<u64>> {
    let opts = &problem.options;
    loop {
        let kept: Vec<u64> =
            select(&acc.entries, &opts.dedup, opts.max_grasps).iter().map(|&i| acc.entries[i].id).collect();
        let pending: Vec<u64> = kept
            .iter()
            .copied()
            .filter(|id| acc.accepted.get(id).is_some_and(|(_, a)| a.grip.is_none()))
            .collect();
        if pending.is_empty() {
            return Some(kept);
        }
        let solved: Vec<Option<Solved>> = pending
            .par_iter()
            .map(|&id| {
                if cancel.is_cancelled() {
                    return None;
                }
                let t = Instant::now();
                let (_, a) = acc.accepted.get(&id)?;
                let (_, c) = cands.get(*index_of.get(&id)?)?;
                let g = grip_of(problem, c, a, mu.get(c.run.hand).copied().unwrap_or(0.5));
                Some((id, g, t.elapsed().as_secs_f64()))
            })
            .collect();
        if solved.iter().any(Option::is_none) {
            return None;
        }
        for (id, g, t) in solved.into_iter().flatten() {
            acc.grip_cpu += t;
            match g {
                Ok(g) => {
                    if let Some((_, a)) = acc.accepted.get_mut(&id) {
                        a.grip = Some(g);
                    }
                }
                Err(why) => {
                    acc.entries.retain(|e| e.id != id);
                    acc.accepted.remove(&id);
                    let rest = index_of.get(&id).and_then(|&i| cands.get(i)).and_then(|(_, c)| c.run.rest);
                    stats.reject(why, rest);
                    // It was counted a force closure when it was accepted.
                    if let Some(rs) = rest.and_then(|r| stats.per_rest.get_mut(r)) {
                        rs.force_closure = rs.force_closure.saturating_sub(1);
                    }
                }
            }
        }
    }
}

//! What a query's earlier iterations proved about its pairs, so later iterations can skip them.
//!
//! In: per evaluated pair (moving piece against an item or a triangle) the step it allowed
//! and its gap, at the motion parameter s₀ of that iteration. Out: whether a later iteration
//! at s, about to step by `cap`, may skip the pair.

use super::gjk::Seed;
use super::pair::Clear;

/// What a piece's query knows about one triangle it measured: [`Known`]'s times and the
/// last GJK simplex.
#[derive(Debug, Clone, Copy)]
pub(super) struct TriEntry {
    pub(super) tri: u32,
    pub(super) safe: (f64, f64),
    pub(super) seed: Seed,
}

/// Reuse of a pair's earlier evaluation within one query. A step Δ a pair allowed at time s₀
/// holds for the whole motion segment: the pair stays beyond τ/2 until s₀ + Δ. Its gap g
/// then, with μ the largest speed of any point of the moving link over the segment, keeps it
/// beyond τ (no touch) until s₀ + (g − τ)/μ. A later iteration at s whose step would end by
/// the first time, at an s before the second, learns nothing new from the pair: it is
/// skipped, and the query's touches are the same.
pub(super) struct Known {
    pub(super) s: f64,
    pub(super) horizon: f64,
    pub(super) tau: f64,
    pub(super) speed: f64,
}

impl Known {
    /// Nothing known yet.
    pub(super) const NOTHING: (f64, f64) = (f64::NEG_INFINITY, f64::NEG_INFINITY);

    /// Whether `slot` already covers a step `cap` from now.
    pub(super) fn cached(&self, slot: &(f64, f64), cap: f64) -> bool {
        slot.0 >= self.s + cap && slot.1 >= self.s
    }

    /// Triangle `tri`'s entry in a piece's list, added when missing.
    pub(super) fn entry(list: &mut Vec<TriEntry>, tri: u32) -> &mut TriEntry {
        let at = list.iter().position(|e| e.tri == tri).unwrap_or_else(|| {
            list.push(TriEntry { tri, safe: Known::NOTHING, seed: Seed::NONE });
            list.len() - 1
        });
        &mut list[at]
    }

    /// Records what an evaluation proved (both times end at the segment's end).
    pub(super) fn record(&self, slot: &mut (f64, f64), clear: Option<Clear>) {
        let Some(c) = clear else { return };
        let free = if self.speed > 0.0 { self.s + (c.gap - self.tau) / self.speed } else { f64::INFINITY };
        slot.0 = slot.0.max((self.s + c.step).min(self.horizon));
        slot.1 = slot.1.max(free.min(self.horizon));
    }
}

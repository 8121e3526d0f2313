//! What a query's earlier iterations proved about its pairs, so later iterations can skip them.
//!
//! In: per evaluated pair (moving piece against an item or a triangle) the step it allowed
//! and its gap, at the motion parameter s₀ of that iteration. Out: whether a later iteration
//! at s, about to step by `max_step`, may skip the pair.

use super::gjk::Seed;
use super::pair::Clearance;

/// What one pair's earlier evaluations proved, as motion parameters (both at most the end of
/// the motion segment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Proof {
    /// The pair stays beyond τ/2 until here: the end of the step it allowed.
    pub(super) step_end: f64,
    /// The pair stays beyond τ (no touch) until here: s₀ + (g − τ)/μ.
    pub(super) free_end: f64,
}

impl Proof {
    /// Nothing proved yet.
    pub(super) const NONE: Proof = Proof { step_end: f64::NEG_INFINITY, free_end: f64::NEG_INFINITY };
}

/// What a piece's query knows about one triangle it measured: its [`Proof`] and the last GJK
/// simplex.
#[derive(Debug, Clone, Copy)]
pub(super) struct TriangleProof {
    pub(super) tri: u32,
    pub(super) proven: Proof,
    pub(super) seed: Seed,
}

/// Reuse of a pair's earlier evaluation within one query. A step Δ a pair allowed at time s₀
/// holds for the whole motion segment: the pair stays beyond τ/2 until s₀ + Δ. Its gap g
/// then, with μ the largest speed of any point of the moving link over the segment, keeps it
/// beyond τ (no touch) until s₀ + (g − τ)/μ. A later iteration at s whose step would end by
/// the first time, at an s before the second, learns nothing new from the pair: it is
/// skipped, and the query's touches are the same.
pub(super) struct ProofCache {
    pub(super) s: f64,
    pub(super) horizon: f64,
    pub(super) tau: f64,
    pub(super) speed: f64,
}

impl ProofCache {
    /// Whether `proof` already covers a step `max_step` from now.
    pub(super) fn covers(&self, proof: &Proof, max_step: f64) -> bool {
        proof.step_end >= self.s + max_step && proof.free_end >= self.s
    }

    /// Triangle `tri`'s entry in a piece's list, added when missing.
    pub(super) fn entry(list: &mut Vec<TriangleProof>, tri: u32) -> &mut TriangleProof {
        let at = list.iter().position(|e| e.tri == tri).unwrap_or_else(|| {
            list.push(TriangleProof { tri, proven: Proof::NONE, seed: Seed::NONE });
            list.len() - 1
        });
        &mut list[at]
    }

    /// Records what an evaluation proved (both times end at the segment's end).
    pub(super) fn record(&self, proof: &mut Proof, clear: Option<Clearance>) {
        let Some(c) = clear else { return };
        let free = if self.speed > 0.0 { self.s + (c.gap - self.tau) / self.speed } else { f64::INFINITY };
        proof.step_end = proof.step_end.max((self.s + c.step).min(self.horizon));
        proof.free_end = proof.free_end.max(free.min(self.horizon));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pair cleared at s₀ = 0.1 for a step of 0.2 with gap g = 1.1 mm, τ = 0.1 mm and largest
    /// speed μ = 5 mm per unit of s: beyond τ/2 until 0.3, beyond τ until 0.1 + 1.0/5 = 0.3;
    /// with g = 0.6 mm only until 0.2. Both cut at the segment's end.
    #[test]
    fn a_proof_covers_exactly_its_step_and_its_free_time() {
        let at = |s: f64| ProofCache { s, horizon: 0.8, tau: 1e-4, speed: 5e-3 };
        let mut p = Proof::NONE;
        assert!(!at(0.1).covers(&p, 0.0));
        at(0.1).record(&mut p, Some(Clearance { step: 0.2, gap: 1.1e-3 }));
        assert!((p.step_end - 0.3).abs() < 1e-12 && (p.free_end - 0.3).abs() < 1e-12, "{p:?}");
        assert!(at(0.15).covers(&p, 0.15 - 1e-9));
        assert!(!at(0.15).covers(&p, 0.15 + 1e-9), "a step past step_end is not covered");
        let mut q = Proof::NONE;
        at(0.1).record(&mut q, Some(Clearance { step: 0.2, gap: 0.6e-3 }));
        assert!((q.free_end - 0.2).abs() < 1e-12, "{q:?}");
        assert!(at(0.19).covers(&q, 0.1));
        assert!(!at(0.21).covers(&q, 0.05), "an iteration after free_end measures again");
        // Nothing is proved past the segment's end, and a touch (no clearance) proves nothing.
        let mut r = Proof::NONE;
        at(0.7).record(&mut r, Some(Clearance { step: 1.0, gap: 1.0 }));
        assert_eq!((r.step_end, r.free_end), (0.8, 0.8));
        at(0.7).record(&mut r, None);
        assert_eq!((r.step_end, r.free_end), (0.8, 0.8));
        // A later, weaker proof never shortens a stronger one.
        at(0.75).record(&mut r, Some(Clearance { step: 0.01, gap: 2e-4 }));
        assert_eq!((r.step_end, r.free_end), (0.8, 0.8));
    }
}

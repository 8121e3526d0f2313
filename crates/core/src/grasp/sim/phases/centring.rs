//! Compliant centring of a finger pair on one DOF (a parallel gripper, or any fingers one DOF
//! closes together): when the first finger touches the object, the DOF keeps closing while
//! the hand shifts so that the touching finger stays where it touched, until another finger of
//! the pair touches, something else does, or the DOF reaches its limit (`docs/conventions.md`,
//! "Closing").
//!
//! In: the candidate between its phases, the DOF. Out: the candidate with the DOF closed and
//! the root shifted; the touches it ended on recorded like any closing motion's.

use super::super::motion::Motion;
use super::super::toc::Touched;
use super::{Candidate, Failure, at_limit, count};
use crate::grasp::hand::JointKind;
use crate::grasp::hand::kinematics::link_poses;
use nalgebra::{Point3, Vector3};

/// Segments of a DOF's travel over which the hand's shift is held constant when the touching
/// finger moves on an arc. Each segment's shift brings the touching finger back to where it
/// touched at the segment's end (the chord, not the tangent), so between the ends it strays by
/// at most the arc's sagitta, `R·Δθ²/8` ≈ 0.016 mm for a pad 5 cm from its joint over a
/// 0.8 rad travel cut in 16, and the strays do not add up.
const SEGMENTS: f64 = 16.0;

/// A DOF's finger pair with a finger touching: which links hold still, which link leads.
pub(super) struct Pair {
    /// Links of the touching fingers (they keep still against the object).
    held: Vec<usize>,
    /// A touching link whose velocity the hand's shift cancels.
    lead: usize,
}

impl Candidate<'_> {
    /// The pair `d` closes, where one applies: `d` moves links of two fingers or more, some
    /// but not all of them touch the object, and nothing else does (a shift would move other
    /// contacts).
    pub(super) fn pair(&self, d: usize) -> Option<Pair> {
        let body = self.body;
        let fingers = &body.dof_fingers[d];
        if fingers.len() < 2 || self.hand.dofs[d].closing_velocity == 0.0 {
            return None;
        }
        let of_pair = |l: usize| body.link_finger[l].is_some_and(|f| fingers.contains(&f));
        let touching: Vec<usize> = (0..self.touching.len()).filter(|&l| self.touching[l]).collect();
        if touching.is_empty() || !touching.iter().all(|&l| of_pair(l)) {
            return None;
        }
        let held_fingers: Vec<usize> = touching.iter().filter_map(|&l| body.link_finger[l]).collect();
        if fingers.iter().all(|f| held_fingers.contains(f)) {
            return None;
        }
        let held = (0..body.link_finger.len())
            .filter(|&l| body.link_finger[l].is_some_and(|f| held_fingers.contains(&f)))
            .collect();
        Some(Pair { held, lead: touching[0] })
    }

    /// Closes `d`, centring its pair where one applies; then `d` stops.
    pub(super) fn settle(&mut self, d: usize) -> Result<(), Failure> {
        if let Some(pair) = self.pair(d) {
            self.centre(d, &pair)?;
        }
        self.stopped[d] = true;
        Ok(())
    }

    /// The centring motion: `d` closes while the root translates so that the lead link stays
    /// where it touched, in one motion where only prismatic joints move the lead (its velocity
    /// is constant), else in [`SEGMENTS`] pieces of the DOF's travel, each ending with the lead
    /// back at its touch.
    fn centre(&mut self, d: usize, pair: &Pair) -> Result<(), Failure> {
        let (hand, body) = (self.hand, self.body);
        let dof = &hand.dofs[d];
        let v = dof.closing_velocity;
        let straight = body.reach[pair.lead].iter().all(|&(j, _)| {
            let jt = &hand.joints[j];
            jt.kind == JointKind::Prismatic || jt.coupling.terms.iter().all(|&(k, _)| k != d)
        });
        let span = (dof.upper - dof.lower).abs();
        let piece = if straight || !span.is_finite() { f64::INFINITY } else { span / SEGMENTS / v.abs() };
        let moving: Vec<usize> = self.all.iter().copied().filter(|l| !pair.held.contains(l)).collect();
        // Where the lead touched: each piece's shift brings it back there at the piece's end,
        // so the drift along an arc never adds up over the pieces.
        let anchor = self.lead_centre(pair.lead, &self.q);
        while !at_limit(hand, &self.q, d) {
            let left = if v > 0.0 { dof.upper - self.q[d] } else { self.q[d] - dof.lower } / v.abs();
            let end = piece.min(if left.is_finite() { left } else { std::f64::consts::TAU / v.abs() });
            if end <= 0.0 {
                break;
            }
            let mut qdot = vec![0.0; self.q.len()];
            qdot[d] = v;
            let mut motion = Motion::new(hand, self.root, self.q.clone(), qdot, end);
            let mut q_end = self.q.clone();
            q_end[d] += v * end;
            motion.velocity = (anchor - self.lead_centre(pair.lead, &q_end)) / end;
            let toc = self.toc(&motion, &moving, &[]);
            count(&mut self.stats, &toc);
            let mut q = Vec::new();
            motion.dofs_at(toc.time, &mut q);
            self.q = q;
            self.root = motion.root_at(toc.time);
            if toc.stalled {
                return Err(Failure::Stalled);
            }
            if !toc.touches.is_empty() {
                for t in &toc.touches {
                    match t.what {
                        Touched::Object(_) => self.touching[t.link] = true,
                        Touched::Obstacle(i) => self.obstacle_contacts.push(super::ObstacleContact {
                            link: t.link,
                            obstacle: i,
                            distance: t.distance,
                        }),
                        Touched::Link(o) => self.finger_contacts.push((t.link, o)),
                    }
                }
                break;
            }
            if toc.time >= left {
                break;
            }
        }
        Ok(())
    }

    /// The centre of the lead link's collision pieces (object frame) with the DOFs at `q` and
    /// the root where it is now.
    fn lead_centre(&self, lead: usize, q: &[f64]) -> Point3<f64> {
        let body = self.body;
        let poses = link_poses(self.hand, q);
        let pieces = &body.link_geoms[lead];
        let sum: Vector3<f64> =
            pieces.iter().map(|&g| (poses[lead] * body.geoms[g].sphere.center).coords).sum();
        self.root * Point3::from(sum / pieces.len().max(1) as f64)
    }
}

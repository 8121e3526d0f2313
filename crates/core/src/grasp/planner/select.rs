//! Ranking and near-duplicate removal: the current best grasps of each hand run.
//!
//! In: every accepted grasp so far ([`Entry`]: id, hand run, score, palm pose, DOFs) and the
//! [`Dedup`] thresholds. Out: the kept ids, best first. Ranking is by the score (epsilon or the
//! resisted disturbance, higher first),
//! ties by candidate id, so the set depends only on which candidates were accepted, never on
//! the order they finished in. Greedy: a grasp is dropped when a better kept grasp of the same
//! hand run is within every threshold (palm position, palm angle, each DOF); each run keeps
//! `max` at most.

use super::Dedup;
use super::candidates::HandRun;
use nalgebra::Isometry3;

/// What the selection needs of an accepted grasp.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Candidate id.
    pub id: u64,
    /// Hand run.
    pub run: HandRun,
    /// What ranks it (epsilon or the resisted disturbance, [`super::Rank`]).
    pub score: f64,
    /// Palm pose at the grasp.
    pub palm_pose: Isometry3<f64>,
    /// DOFs at the grasp.
    pub dofs: Vec<f64>,
}

/// Whether two grasps are near-duplicates. The rotation angle between unit quaternions is
/// `2·acos(|q₁·q₂|)`, so it is within `θ` exactly when `|q₁·q₂| ≥ cos(θ/2)`.
pub fn duplicate(a: &Entry, b: &Entry, d: &Dedup) -> bool {
    a.run == b.run
        && (a.palm_pose.translation.vector - b.palm_pose.translation.vector).norm() <= d.position
        && a.dofs.iter().zip(&b.dofs).all(|(x, y)| (x - y).abs() <= d.dofs)
        && a.palm_pose.rotation.coords.dot(&b.palm_pose.rotation.coords).abs() >= (d.angle / 2.0).cos()
}

/// The kept entries (indices into `entries`), best first.
pub fn select(entries: &[Entry], d: &Dedup, max: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..entries.len()).collect();
    order.sort_by(|&a, &b| {
        entries[b].score.total_cmp(&entries[a].score).then(entries[a].id.cmp(&entries[b].id))
    });
    let mut kept: Vec<usize> = Vec::new();
    let mut per_run: Vec<(HandRun, usize)> = Vec::new();
    for i in order {
        let e = &entries[i];
        let count = per_run.iter().find(|(r, _)| *r == e.run).map_or(0, |c| c.1);
        if count >= max {
            continue;
        }
        if kept.iter().any(|&k| duplicate(&entries[k], e, d)) {
            continue;
        }
        kept.push(i);
        match per_run.iter_mut().find(|(r, _)| *r == e.run) {
            Some(c) => c.1 += 1,
            None => per_run.push((e.run, 1)),
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn entry(id: u64, eps: f64, x: f64, q: f64) -> Entry {
        Entry {
            id,
            run: HandRun { hand: 0, half: None, rest: None },
            score: eps,
            palm_pose: Isometry3::translation(x, 0.0, 0.0),
            dofs: vec![q],
        }
    }

    #[test]
    fn keeps_the_best_of_near_duplicates_and_breaks_ties_by_id() {
        let d = Dedup::default();
        let e = vec![
            entry(0, 0.1, 0.0, 0.0),
            entry(1, 0.2, 0.004, 0.0), // beats 0, within 4 mm
            entry(2, 0.2, 0.1, 0.0),   // same epsilon as 1, farther: kept after 1
            entry(3, 0.05, 0.1, 0.06), // near 2 in place but DOF differs by 0.06: kept
            entry(4, 0.05, 0.1, 0.04), // a duplicate of 2
        ];
        let kept: Vec<u64> = select(&e, &d, 10).iter().map(|&i| e[i].id).collect();
        assert_eq!(kept, vec![1, 2, 3]);
        let kept: Vec<u64> = select(&e, &d, 2).iter().map(|&i| e[i].id).collect();
        assert_eq!(kept, vec![1, 2]);
        // Rotation beyond 10° is not a duplicate.
        let mut r = entry(5, 0.3, 0.0, 0.0);
        r.palm_pose.rotation = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::z() * 0.2);
        assert!(!duplicate(&r, &e[0], &d));
    }
}

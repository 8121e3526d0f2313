//! Stored grasps back into the planner's grasps (what the app shows when it reopens an object),
//! and the one spelling of a bimanual half in the `grasps.half` column.
//!
//! In: a [`StoredGrasp`] and the hand it names. Out: a [`PlannedGrasp`].

use super::grasps::StoredGrasp;
use crate::grasp::hand::Hand;
use crate::grasp::planner::{Half, PlannedContact, PlannedGrasp};

/// How a bimanual half is spelled in the `grasps.half` column.
pub fn half_name(h: Half) -> &'static str {
    match h {
        Half::Positive => "positive",
        Half::Negative => "negative",
    }
}

impl StoredGrasp {
    /// The planner's grasp this row was written from, for `hand` (at index `hand_index` of the
    /// caller's hand list; it must be the hand the row names). None when a contact names a link
    /// the hand does not have. Bimanual partners are not stored: they come back empty.
    pub fn to_planned(&self, hand_index: usize, hand: &Hand) -> Option<PlannedGrasp> {
        let contacts = self
            .contacts
            .iter()
            .map(|c| {
                Some(PlannedContact { point: c.point, normal: c.normal, link: hand.link_index(&c.link)? })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(PlannedGrasp {
            id: self.rank as u64,
            hand: hand_index,
            side: hand.side,
            half: self
                .half
                .as_deref()
                .map(|h| if h == half_name(Half::Positive) { Half::Positive } else { Half::Negative }),
            preshape: self.preshape.clone(),
            palm_pose: self.palm_pose,
            start_pose: self.start_pose,
            start_dofs: self.start_dofs.clone(),
            approach: self.approach,
            dofs: self.dofs.clone(),
            contacts,
            epsilon: self.epsilon,
            epsilon_upper: self.epsilon_upper,
            volume: self.volume,
            forces: self.forces.clone(),
            torques: self.torques.clone(),
            theta_ref: self.theta_ref.clone(),
            stable_planes: self.stable_planes.clone(),
            regrasp_pairs: self.regrasp_pairs.clone(),
            bimanual_pairs: Vec::new(),
        })
    }
}

//! The teacher's edits of stable planes applied to the document: a computed plane tilted becomes
//! a manual plane replacing it (its index and probability kept), a manual plane tilted changes.
//!
//! In: a plane index into [`App::stable_planes`] and a new normal. Out: one undo step, or a
//! status message when the normal is unusable.

use super::App;
use crate::document::ManualPlane;

impl App {
    /// [`Action::SetPlaneNormal`].
    pub(super) fn set_plane_normal(&mut self, k: usize, normal: nalgebra::Vector3<f64>) {
        let computed = self.object.model.properties.stable_planes.len();
        let at = if k < computed {
            self.doc.planes.iter().position(|p| p.replaces == Some(k))
        } else {
            let j =
                self.doc.planes.iter().enumerate().filter(|(_, p)| p.replaces.is_none()).nth(k - computed);
            match j {
                Some((j, _)) => Some(j),
                None => return,
            }
        };
        let name = match at {
            Some(j) => self.doc.planes[j].name.clone(),
            None => format!("edit of plane {k}"),
        };
        let props = &self.object.model.properties;
        match ManualPlane::supporting(name, normal, &props.hull.vertices, &props.center_of_mass) {
            Ok(mut p) => {
                p.replaces = (k < computed).then_some(k);
                p.probability = at.and_then(|j| self.doc.planes[j].probability);
                self.edit_with(|d| match at {
                    Some(j) => d.planes[j] = p,
                    None => d.planes.push(p),
                });
            }
            Err(e) => self.status = format!("stable plane {k}: {e}"),
        }
    }
}

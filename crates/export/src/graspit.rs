//! A grasp as a GraspIt! world file, for hands GraspIt! itself describes (the DLR hand and the
//! others loaded from a GraspIt! robot XML).
//!
//! In: the object's GraspIt! (or mesh) file, one [`ExportGrasp`]. Out: the world XML. GraspIt!
//! works in millimetres: the object sits at the identity, the robot's `fullTransform` is the
//! hand's root pose `palm_pose · palm⁻¹` in the object frame, `(w x y z)[x y z]` with the
//! translation in mm; `dofValues` are the DOFs in GraspIt!'s order (the order semgrasp reads them
//! in), revolute in radians and prismatic in mm (`docs/formats.md`).

use crate::{ExportError, ExportGrasp};
use nalgebra::Isometry3;
use semgrasp_core::grasp::hand::JointKind;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// `(w x y z)[x y z]` with the translation in mm, as GraspIt! writes a pose.
pub fn full_transform(p: &Isometry3<f64>) -> String {
    let (t, q) = (p.translation.vector * 1000.0, p.rotation.quaternion());
    format!("({} {} {} {})[{} {} {}]", q.w, q.i, q.j, q.k, t.x, t.y, t.z)
}

/// The world of `grasp` on the object file `object`, with the final DOFs (`dofs`) or the start
/// (`start`: the start pose and preshape, from which GraspIt!'s auto-grasp closes).
pub fn world(object: &str, grasp: &ExportGrasp<'_>, start: bool) -> Result<String, ExportError> {
    grasp.check()?;
    let hand = grasp.hand;
    let is_graspit =
        hand.source.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("xml"));
    if !is_graspit {
        return Err(ExportError::Unsupported(format!(
            "hand {} is not a GraspIt! hand (its description is {}); the graspit format needs a GraspIt! robot XML",
            hand.name,
            hand.source.display()
        )));
    }
    // A DOF's unit is its joints' (GraspIt! DOFs drive joints of one kind).
    let prismatic: Vec<bool> = (0..hand.dofs.len())
        .map(|k| {
            hand.joints
                .iter()
                .any(|j| j.kind == JointKind::Prismatic && j.coupling.terms.iter().any(|&(d, _)| d == k))
        })
        .collect();
    let (pose, q) = if start { (grasp.start_pose, grasp.start_dofs) } else { (grasp.palm_pose, grasp.dofs) };
    let root = grasp.root_at(&pose);
    let dofs: Vec<String> =
        q.iter().zip(&prismatic).map(|(v, p)| format!("{}", if *p { v * 1000.0 } else { *v })).collect();
    Ok(format!(
        "<?xml version=\"1.0\" ?>\n<world>\n    <graspableBody>\n        <filename>{}</filename>\n        \
         <transform>\n            <fullTransform>(1 0 0 0)[0 0 0]</fullTransform>\n        </transform>\n    \
         </graspableBody>\n    <robot>\n        <filename>{}</filename>\n        <dofValues>{}</dofValues>\n        \
         <transform>\n            <fullTransform>{}</fullTransform>\n        </transform>\n    </robot>\n</world>\n",
        esc(object),
        esc(&hand.source.display().to_string()),
        dofs.join(" "),
        full_transform(&root)
    ))
}

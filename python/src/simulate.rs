//! `semgrasp._native.simulate`: one grasp candidate approached and closed, as `semgrasp
//! simulate --json` runs it (same defaults), the result as a dict.

use crate::arrays;
use crate::hand::Hand;
use crate::object::Object;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use semgrasp_core::grasp::sim::{
    GraspStart, HandBody, ObjectShape, Scene, SimOptions, default_dofs, default_palm_pose, simulate as run,
};

/// Simulates one grasp (see `semgrasp.simulate`).
#[pyfunction]
#[pyo3(signature = (object, hand, palm_pose=None, preshape=None, dofs=None, approach=None, threshold=None))]
#[expect(clippy::too_many_arguments, reason = "the Python wrapper's keywords, one for one")]
pub fn simulate<'py>(
    py: Python<'py>,
    object: &Object,
    hand: &Hand,
    palm_pose: Option<&Bound<'py, PyAny>>,
    preshape: Option<&str>,
    dofs: Option<&Bound<'py, PyAny>>,
    approach: Option<&Bound<'py, PyAny>>,
    threshold: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let h = hand.hand.clone();
    let sim =
        SimOptions { threshold: threshold.unwrap_or(SimOptions::default().threshold), ..Default::default() };
    if !(sim.threshold.is_finite() && sim.threshold > 0.0) {
        return Err(crate::error::msg(format!(
            "threshold must be a positive length in metres, not {}",
            sim.threshold
        )));
    }
    let q = match (preshape, dofs) {
        (Some(_), Some(_)) => return Err(crate::error::msg("give preshape or dofs, not both")),
        (Some(n), None) => h
            .preshape(n)
            .ok_or_else(|| crate::error::msg(format!("hand {} has no preshape {n:?}", h.name)))?
            .dofs
            .clone(),
        (None, Some(d)) => arrays::vector_of(d, Some(h.dofs.len()), &format!("dofs of {}", h.name))?,
        (None, None) => default_dofs(&h),
    };
    let palm = palm_pose.map(|p| arrays::isometry(p, "palm_pose")).transpose()?;
    let approach = approach.map(|a| arrays::vector_of(a, Some(3), "approach")).transpose()?;
    let object_name = object.name.clone();
    let model = object.model.clone();
    let g = crate::cancel::run(py, "semgrasp-py-simulate", |_| -> PyResult<_> {
        let shape = ObjectShape::new(&model.mesh)
            .map_err(|e| crate::error::with(&format!("object {object_name}"), &e))?;
        let palm = palm.unwrap_or_else(|| default_palm_pose(&h, &shape));
        let body = HandBody::new(&h).map_err(|e| crate::error::with("", &e))?;
        let scene = Scene::new(shape);
        let start = GraspStart {
            palm_pose: palm,
            dofs: q,
            approach: approach.map(|a| nalgebra::Vector3::new(a[0], a[1], a[2])),
            spin: None,
            depth: None,
        };
        run(&h, &body, &scene, &start, &sim).map_err(|e| crate::error::with("", &e))
    })??;
    let name = |l: usize| h.links[l].name.clone();
    let d = PyDict::new(py);
    d.set_item("hand", &h.name)?;
    d.set_item("object", &object.name)?;
    d.set_item("palm_pose", arrays::pose(py, &g.palm_pose)?)?;
    d.set_item("dofs", arrays::vector(py, &g.dofs))?;
    d.set_item("link_poses", arrays::poses(py, &g.link_poses)?)?;
    let points: Vec<[f64; 3]> = g.contacts.iter().map(|c| c.point.coords.into()).collect();
    let normals: Vec<[f64; 3]> = g.contacts.iter().map(|c| c.normal.into_inner().into()).collect();
    d.set_item("contact_points", arrays::rows(py, &points)?)?;
    d.set_item("contact_normals", arrays::rows(py, &normals)?)?;
    d.set_item("contact_links", g.contacts.iter().map(|c| name(c.link)).collect::<Vec<_>>())?;
    d.set_item(
        "contact_fingers",
        g.contacts.iter().map(|c| c.finger.map(|f| h.fingers[f].name.clone())).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "contact_distances",
        arrays::vector(py, &g.contacts.iter().map(|c| c.distance).collect::<Vec<_>>()),
    )?;
    d.set_item("obstacle_contacts", g.obstacle_contacts.iter().map(|o| name(o.link)).collect::<Vec<_>>())?;
    d.set_item(
        "finger_contacts",
        g.finger_contacts.iter().map(|&(a, b)| (name(a), name(b))).collect::<Vec<_>>(),
    )?;
    d.set_item("failure", g.failure.as_ref().map(ToString::to_string))?;
    d.set_item("toc_queries", g.stats.toc_queries)?;
    d.set_item("iterations", g.stats.iterations)?;
    d.set_item("iterations_per_query", g.stats.iterations_per_query())?;
    d.set_item("seconds", g.stats.elapsed.as_secs_f64())?;
    Ok(d)
}

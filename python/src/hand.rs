//! `semgrasp._native.Hand`: a robot hand (built-in name, sidecar, bare URDF or GraspIt! XML,
//! found on the hand search path), its description as a dict, and forward kinematics.

use crate::arrays;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::{HandPath, builtin};
use std::path::PathBuf;
use std::sync::Arc;

/// The hand search path of a call: `hand_path` folders first, then `$SEMGRASP_HANDS`.
pub fn search(hand_path: &[PathBuf]) -> HandPath {
    HandPath::with_env(hand_path.iter().cloned())
}

/// A loaded hand (shared, immutable).
#[pyclass(frozen, module = "semgrasp._native")]
pub struct Hand {
    /// The hand.
    pub hand: Arc<semgrasp_core::grasp::hand::Hand>,
}

#[pymethods]
impl Hand {
    /// Loads a built-in hand by name (`semgrasp hand list`) or a `.json` sidecar, `.urdf` or
    /// GraspIt! `.xml` by path; `hand_path` folders are searched for descriptions before
    /// `$SEMGRASP_HANDS`.
    #[staticmethod]
    #[pyo3(signature = (name_or_path, hand_path=Vec::new()))]
    fn load(py: Python<'_>, name_or_path: &str, hand_path: Vec<PathBuf>) -> PyResult<Hand> {
        let search = search(&hand_path);
        let hand = crate::cancel::run(py, "semgrasp-py-hand", |_| {
            builtin::load_in(name_or_path, &Default::default(), &search)
                .map_err(|e| crate::error::with("", &e))
        })??;
        Ok(Hand { hand: Arc::new(hand) })
    }

    /// Its name.
    #[getter]
    fn name(&self) -> &str {
        &self.hand.name
    }

    /// The description: side, DOFs with limits, closing velocities, stiffness and effort,
    /// links, joints, fingers, preshapes, palm pose and approach (`semgrasp hand show --json`).
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let h = &self.hand;
        let d = PyDict::new(py);
        d.set_item("name", &h.name)?;
        d.set_item("side", h.side.name())?;
        d.set_item("source", h.source.display().to_string())?;
        d.set_item("root", &h.links[h.root].name)?;
        let dofs = PyList::empty(py);
        for f in &h.dofs {
            let e = PyDict::new(py);
            e.set_item("name", &f.name)?;
            e.set_item("lower", f.lower)?;
            e.set_item("upper", f.upper)?;
            e.set_item("closing_velocity", f.closing_velocity)?;
            e.set_item("stiffness", f.stiffness)?;
            e.set_item("effort", f.effort)?;
            dofs.append(e)?;
        }
        d.set_item("dofs", dofs)?;
        d.set_item("links", h.links.iter().map(|l| l.name.clone()).collect::<Vec<_>>())?;
        let joints = PyList::empty(py);
        for j in &h.joints {
            let e = PyDict::new(py);
            e.set_item("name", &j.name)?;
            e.set_item("kind", format!("{:?}", j.kind).to_lowercase())?;
            e.set_item("parent", &h.links[j.parent].name)?;
            e.set_item("child", &h.links[j.child].name)?;
            let c: Vec<(String, f64)> =
                j.coupling.terms.iter().map(|&(k, m)| (h.dofs[k].name.clone(), m)).collect();
            e.set_item("coupling", c)?;
            e.set_item("offset", j.coupling.offset)?;
            joints.append(e)?;
        }
        d.set_item("joints", joints)?;
        let fingers = PyList::empty(py);
        for f in &h.fingers {
            let e = PyDict::new(py);
            e.set_item("name", &f.name)?;
            e.set_item("links", f.links.iter().map(|&l| h.links[l].name.clone()).collect::<Vec<_>>())?;
            e.set_item("tip_link", &h.links[f.tip_link].name)?;
            e.set_item("tip", arrays::vector(py, &f.tip))?;
            fingers.append(e)?;
        }
        d.set_item("fingers", fingers)?;
        let pre = PyDict::new(py);
        for p in &h.preshapes {
            pre.set_item(&p.name, arrays::vector(py, &p.dofs))?;
        }
        d.set_item("preshapes", pre)?;
        d.set_item("palm_pose", arrays::pose(py, &h.palm)?)?;
        d.set_item("approach", arrays::vector(py, h.approach.as_slice()))?;
        d.set_item("palm_center", arrays::vector(py, &h.palm_center))?;
        d.set_item("material", &h.material)?;
        d.set_item("derived", &h.derived)?;
        Ok(d)
    }

    /// Every link's pose, `(links, 4, 4)`, for DOF values `dofs`: in the hand's root frame, or,
    /// given the palm pose of a grasp (object frame), in the object frame.
    #[pyo3(signature = (dofs, palm_pose=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        dofs: &Bound<'py, PyAny>,
        palm_pose: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
        let h = &self.hand;
        let q = arrays::vector_of(dofs, Some(h.dofs.len()), &format!("dofs of {}", h.name))?;
        let mut poses = link_poses(h, &q);
        if let Some(p) = palm_pose {
            let root = arrays::isometry(p, "palm_pose")? * h.palm.inverse();
            for x in &mut poses {
                *x = root * *x;
            }
        }
        arrays::poses(py, &poses)
    }
}

/// The built-in hands' names (whether or not their descriptions are on the search path).
#[pyfunction]
pub fn builtin_hands() -> PyResult<Vec<String>> {
    Ok(builtin::builtin().map_err(|e| crate::error::with("", &e))?.into_iter().map(|(n, _)| n).collect())
}

//! `semgrasp._native.Object`: an object model loaded from a mesh file (or the embedded default
//! mug), and its physical properties as a dict of NumPy arrays.

use crate::arrays;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use semgrasp_core::semantics::stable::PlaneKind;
use semgrasp_core::semantics::{LoadOptions, ObjectModel, Units, default_object};
use std::sync::Arc;

/// A loaded object model (shared, immutable).
#[pyclass(frozen, module = "semgrasp._native")]
pub struct Object {
    /// Its display name: the path given, or `default mug`.
    pub name: String,
    /// The model.
    pub model: Arc<ObjectModel>,
}

#[pymethods]
impl Object {
    /// Loads a mesh file (OBJ, PLY, STL, Inventor, GraspIt! XML); `path=None` is the embedded
    /// default mug. `mass` in kg (default: the file's, else the material's), `units` one of
    /// `m`, `cm`, `mm` (default: detected from the size), `material` a name of the material
    /// table (how the mass is spread: solid or shell; default the file's, else `filled`),
    /// `density` in kg/m³ (a solid of that density instead).
    #[staticmethod]
    #[pyo3(signature = (path=None, mass=None, units=None, density=None, texture=false, material=None))]
    fn load(
        py: Python<'_>,
        path: Option<std::path::PathBuf>,
        mass: Option<f64>,
        units: Option<&str>,
        density: Option<f64>,
        texture: bool,
        material: Option<&str>,
    ) -> PyResult<Object> {
        let units = match units {
            None => None,
            Some(u) => Some(
                Units::from_name(u)
                    .ok_or_else(|| crate::error::msg(format!("units must be m, cm or mm, not {u:?}")))?,
            ),
        };
        let material = material
            .map(semgrasp_core::semantics::material::material)
            .transpose()
            .map_err(|e| crate::error::msg(e.to_string()))?;
        let body = density.map(|density| semgrasp_core::semantics::material::Body::Solid { density });
        let opts = LoadOptions { decode_texture: texture, mass, units, body, material };
        let name = path.as_ref().map_or("default mug".to_string(), |p| p.display().to_string());
        let loaded = crate::cancel::run(py, "semgrasp-py-load", |_| match &path {
            Some(p) => ObjectModel::load(p, &opts).map_err(|e| crate::error::with("", &e)),
            None => default_object::default_model(&opts)
                .map_err(|e| crate::error::with("building the default object", &e)),
        })??;
        Ok(Object { name, model: Arc::new(loaded) })
    }

    /// Its display name (the path given, or `default mug`).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The properties: mesh, mass properties, hull, stable planes, box, middle planes.
    fn properties<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.model;
        let p = &m.properties;
        let d = PyDict::new(py);
        d.set_item("name", &self.name)?;
        d.set_item("source", &m.source)?;
        d.set_item("units", m.units.name())?;
        d.set_item(
            "vertices",
            arrays::rows(py, &m.mesh.positions.iter().map(|v| v.coords.into()).collect::<Vec<[f64; 3]>>())?,
        )?;
        d.set_item("triangles", arrays::index_rows(py, &m.mesh.triangles)?)?;
        d.set_item("watertight", p.watertight)?;
        d.set_item("volume", p.volume)?;
        d.set_item("mass_volume", p.mass_volume)?;
        d.set_item("hull_volume", p.hull_volume)?;
        d.set_item("mass", p.mass)?;
        d.set_item("mass_method", &p.mass_method)?;
        d.set_item("mass_body", &p.mass_body)?;
        d.set_item("material", &m.material)?;
        d.set_item("center_of_mass", arrays::vector(py, p.center_of_mass.coords.as_slice()))?;
        d.set_item("inertia", arrays::matrix3(py, &p.inertia)?)?;
        d.set_item("torque_radius", p.torque_radius)?;
        d.set_item(
            "hull_vertices",
            arrays::rows(py, &p.hull.vertices.iter().map(|v| v.coords.into()).collect::<Vec<[f64; 3]>>())?,
        )?;
        d.set_item("hull_triangles", arrays::index_rows(py, &p.hull.triangles)?)?;
        let planes = PyList::empty(py);
        for s in &p.stable_planes {
            let e = PyDict::new(py);
            e.set_item(
                "kind",
                match s.kind {
                    PlaneKind::Facet => "facet",
                    PlaneKind::Rolling => "rolling",
                },
            )?;
            e.set_item("normal", arrays::vector(py, s.normal.as_slice()))?;
            e.set_item("point", arrays::vector(py, s.point.coords.as_slice()))?;
            e.set_item("probability", s.probability)?;
            e.set_item("margin", s.margin)?;
            e.set_item("axis", s.axis.map(|a| arrays::vector(py, a.as_slice())))?;
            e.set_item("members", s.members)?;
            planes.append(e)?;
        }
        d.set_item("stable_planes", planes)?;
        let obb = PyDict::new(py);
        obb.set_item("center", arrays::vector(py, p.obb.center.coords.as_slice()))?;
        obb.set_item("axes", arrays::rows(py, &p.obb.axes.map(Into::into))?)?;
        obb.set_item("half_extents", arrays::vector(py, &p.obb.half_extents))?;
        d.set_item("bounding_box", obb)?;
        let middle = PyList::empty(py);
        for mp in &p.middle_planes {
            let e = PyDict::new(py);
            e.set_item("point", arrays::vector(py, mp.point.coords.as_slice()))?;
            e.set_item("normal", arrays::vector(py, mp.normal.as_slice()))?;
            middle.append(e)?;
        }
        d.set_item("middle_planes", middle)?;
        d.set_item("warnings", &m.warnings)?;
        Ok(d)
    }
}

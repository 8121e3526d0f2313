//! The object model: a loaded, cleaned, measured object.
//!
//! In: a mesh file path (or the embedded default object) and [`LoadOptions`]. Out: an
//! [`ObjectModel`]: the mesh in metres, what the import and clean-up did, the texture, and the
//! physical properties, with the time geometry and properties took apart from texture decoding.

use super::cleanup::{CleanupReport, clean};
use super::material::{Body, Material};
use super::properties::{PhysicalProperties, PropertyOptions, compute};
use super::{Mesh, MeshError, UnitSource, Units, io};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to load an object.
#[derive(Debug, Clone, Copy)]
pub struct LoadOptions {
    /// Override the file's unit (else the format's or the detected one).
    pub units: Option<Units>,
    /// The object's mass in kg (else the file's, else the body's: density × volume or area).
    pub mass: Option<f64>,
    /// How the mass is spread, and the mass when none is known (e.g. `--density`). `None`: the
    /// material's body.
    pub body: Option<Body>,
    /// What the object is made of (else the file's material, else
    /// [`DEFAULT_MATERIAL`](super::material::DEFAULT_MATERIAL)): its body when `body` is
    /// `None`, and its name on the model for friction.
    pub material: Option<&'static Material>,
    /// Decode the texture image.
    pub decode_texture: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions { units: None, mass: None, body: None, material: None, decode_texture: true }
    }
}

/// A decoded texture.
#[derive(Debug, Clone)]
pub struct Texture {
    /// Where it came from (`None` for a generated one).
    pub path: Option<PathBuf>,
    /// Its pixels, sRGB, rows top to bottom.
    pub image: image::RgbaImage,
}

/// A loaded object and everything derived from it.
#[derive(Debug, Clone)]
pub struct ObjectModel {
    /// The source file, or `builtin:mug` for the default object.
    pub source: String,
    /// The unit the file was read in.
    pub units: Units,
    /// How that unit was chosen.
    pub unit_source: UnitSource,
    /// Vertices as read.
    pub input_vertices: usize,
    /// Triangles as read (after n-gon triangulation).
    pub input_triangles: usize,
    /// The cleaned mesh in metres.
    pub mesh: Mesh,
    /// What the clean-up changed.
    pub cleanup: CleanupReport,
    /// The decoded texture, if any.
    pub texture: Option<Texture>,
    /// A material the file names (GraspIt! XML).
    pub material: Option<String>,
    /// The physical properties.
    pub properties: PhysicalProperties,
    /// Warnings met on the way (also printed by the CLI).
    pub warnings: Vec<String>,
    /// Seconds for geometry import and all properties (texture decoding excluded).
    pub seconds: f64,
    /// Seconds for texture decoding, `None` when none was decoded.
    pub texture_seconds: Option<f64>,
}

impl ObjectModel {
    /// Loads a mesh file (OBJ + MTL + texture, PLY, STL, Inventor `.iv`, GraspIt! object XML),
    /// cleans it up and computes its physical properties.
    ///
    /// ```
    /// use semgrasp_core::semantics::{LoadOptions, ObjectModel, Units};
    /// # let dir = std::env::temp_dir().join(format!("semgrasp-doc-load-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// let path = dir.join("tetra.obj");
    /// // A tetrahedron with 10 cm legs along the axes.
    /// std::fs::write(&path, "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n").unwrap();
    /// let model = ObjectModel::load(&path, &LoadOptions { units: Some(Units::M), ..Default::default() }).unwrap();
    /// let p = &model.properties;
    /// let volume = p.volume.expect("a closed mesh has a volume");
    /// assert!((volume - 0.1f64.powi(3) / 6.0).abs() < 1e-12);
    /// assert!(!p.stable_planes.is_empty());
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn load(path: &Path, opts: &LoadOptions) -> Result<ObjectModel, MeshError> {
        let t0 = Instant::now();
        let mut loaded = io::read(path)?;
        // The file's material spreads the mass unless the caller names one.
        let mut opts = *opts;
        let named = opts.material.map(|m| m.name.to_string()).or(loaded.material.clone());
        if opts.material.is_none()
            && let Some(name) = &loaded.material
        {
            match super::material::material(name) {
                Ok(m) => opts.material = Some(m),
                Err(e) => loaded
                    .warnings
                    .push(format!("{}: {e}; its mass is spread as the default", path.display())),
            }
        }
        let mut model = Self::from_mesh(
            path.display().to_string(),
            loaded.mesh,
            path,
            &opts,
            loaded.format_units,
            loaded.mass,
            loaded.warnings,
            t0,
        )?;
        model.material = named;
        if let Some(tex) = model.mesh.texture_path().cloned().filter(|_| opts.decode_texture) {
            let t1 = Instant::now();
            match image::open(&tex) {
                Ok(img) => {
                    model.texture = Some(Texture { path: Some(tex), image: img.to_rgba8() });
                    model.texture_seconds = Some(t1.elapsed().as_secs_f64());
                }
                Err(e) => model.warnings.push(format!(
                    "{}: texture cannot be decoded ({e}); geometry loaded without it",
                    tex.display()
                )),
            }
        }
        Ok(model)
    }

    /// Builds a model from a mesh in file units (the readers' output).
    #[expect(clippy::too_many_arguments, reason = "the loader's phases hand over every part of the model")]
    pub fn from_mesh(
        source: String,
        mut mesh: Mesh,
        file: &Path,
        opts: &LoadOptions,
        format_units: Option<Units>,
        file_mass: Option<f64>,
        mut warnings: Vec<String>,
        t0: Instant,
    ) -> Result<ObjectModel, MeshError> {
        let (input_vertices, input_triangles) = (mesh.positions.len(), mesh.triangles.len());
        if input_vertices == 0 {
            return Err(MeshError::invalid(file, "the file holds no vertices"));
        }
        // The extent the unit is detected from and checked against, over the used vertices.
        let used_diagonal = mesh.used_diagonal();
        let (units, unit_source) = match (opts.units, format_units) {
            (Some(u), _) => (u, UnitSource::Given),
            (None, Some(u)) => (u, UnitSource::Format),
            (None, None) => {
                let d = used_diagonal;
                let u = Units::detect(d);
                if u != Units::M {
                    warnings.push(format!(
                        "{}: bounding-box diagonal is {d:.4} file units, too large for metres: read as {}; pass --units to override",
                        file.display(),
                        u.name()
                    ));
                }
                (u, UnitSource::Detected)
            }
        };
        mesh.scale(units.scale());
        check_extent(&mesh, used_diagonal * units.scale(), file, units)?;
        let cleanup = clean(&mut mesh);
        if input_triangles > 0 && mesh.triangles.is_empty() {
            return Err(MeshError::invalid(
                file,
                format!("all {input_triangles} triangles are degenerate (zero area)"),
            ));
        }
        if let Some(m) = opts.mass.or(file_mass).filter(|m| !(m.is_finite() && *m > 0.0)) {
            return Err(MeshError::invalid(file, format!("mass {m} kg must be a positive number")));
        }
        let body = opts.body.or(opts.material.map(|m| m.body)).unwrap_or_default();
        if !body.is_valid() {
            return Err(MeshError::invalid(
                file,
                format!("{body:?}: densities and thicknesses must be positive numbers"),
            ));
        }
        let popts = PropertyOptions { mass: opts.mass.or(file_mass), body, ..Default::default() };
        let properties =
            compute(&mesh, &popts).map_err(|source| MeshError::Hull { file: file.to_path_buf(), source })?;
        Ok(ObjectModel {
            source,
            units,
            unit_source,
            input_vertices,
            input_triangles,
            mesh,
            cleanup,
            texture: None,
            material: opts.material.map(|m| m.name.to_string()),
            properties,
            warnings,
            seconds: t0.elapsed().as_secs_f64(),
            texture_seconds: None,
        })
    }
}

/// The largest bounding-box diagonal of an object semgrasp accepts, in metres: nothing a hand
/// grasps is this large, so a bigger one is a stray vertex or a unit mistake.
pub const MAX_EXTENT: f64 = 1000.0;

/// Refuses an object whose used vertices span `diagonal` metres, more than [`MAX_EXTENT`] (or
/// overflow), naming the vertex farthest out; the clean-up would otherwise call every triangle
/// degenerate.
fn check_extent(mesh: &Mesh, diagonal: f64, file: &Path, units: Units) -> Result<(), MeshError> {
    if diagonal.is_finite() && diagonal <= MAX_EXTENT {
        return Ok(());
    }
    let far = mesh
        .used_points()
        .max_by(|a, b| a.1.coords.amax().total_cmp(&b.1.coords.amax()))
        .map(|(i, p)| {
            format!("; vertex number {} of the file is at ({:e}, {:e}, {:e}) m", i + 1, p.x, p.y, p.z)
        })
        .unwrap_or_default();
    Err(MeshError::invalid(
        file,
        format!(
            "the object spans {diagonal:e} m read in {} (more than {MAX_EXTENT} m){far}: a stray vertex, or the wrong --units",
            units.name()
        ),
    ))
}

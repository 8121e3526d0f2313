//! An object opened in the app with everything derived once: the planner's prepared object
//! (superquadrics cached), the render mesh and texture, and the hands for a setting.
//!
//! In: a file, the embedded default mug, or an object database entry. Out: [`LoadedObject`]
//! and [`HandSet`], shared by `Arc` with the planner worker and the renderer.

use super::document::{PlanSettings, SideChoice};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{PlanHand, PlanObject};
use semgrasp_core::grasp::superquadric::{DecomposeOptions, Superquadric};
use semgrasp_core::semantics::object::Texture;
use semgrasp_core::semantics::{LoadOptions, ObjectModel, Units, default_object};
use semgrasp_render::{MeshData, TextureData};
use semgrasp_store::Store;
use semgrasp_view::{Assets, HandMeshes, object_mesh, object_texture};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// App errors, each naming what it concerns.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// An object could not be opened.
    #[error("cannot open {name}: {source}")]
    Open {
        /// The file or database entry.
        name: String,
        /// Why.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A hand could not be loaded.
    #[error("cannot load hand {name}: {source}")]
    Hand {
        /// Its name.
        name: String,
        /// Why.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A stored texture that does not decode.
    #[error("object {name}: texture {file}: {source}")]
    Texture {
        /// The object.
        name: String,
        /// The texture's file name.
        file: String,
        /// The decoder's error.
        source: image::ImageError,
    },
    /// The object database refused.
    #[error("object database {}: {source}", path.display())]
    Store {
        /// The database file.
        path: PathBuf,
        /// Why.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// An opened object.
#[derive(Debug, Clone)]
pub struct LoadedObject {
    /// Display name (and database name).
    pub name: String,
    /// The file it came from (None: the embedded mug or a database entry).
    pub source: Option<PathBuf>,
    /// The object model.
    pub model: Arc<ObjectModel>,
    /// The planner's view of it (collision shape, superquadrics, planes).
    pub plan: Arc<PlanObject>,
    /// Render mesh.
    pub mesh: Arc<MeshData>,
    /// Render texture.
    pub texture: Option<Arc<TextureData>>,
    /// Superquadric parts (for the overlay).
    pub superquadrics: Vec<Superquadric>,
    /// Seconds spent opening it (load, properties, decomposition).
    pub seconds: f64,
}

impl LoadedObject {
    /// Derives everything from a model.
    pub fn from_model(
        name: &str,
        model: ObjectModel,
        source: Option<PathBuf>,
        t0: Instant,
    ) -> Result<Self, AppError> {
        let plan = PlanObject::new(name, &model, &DecomposeOptions::default())
            .map_err(|e| AppError::Open { name: name.into(), source: e.into() })?;
        let superquadrics = plan.decomposition.parts.iter().map(|p| p.sq.clone()).collect();
        Ok(LoadedObject {
            name: name.into(),
            source,
            mesh: Arc::new(object_mesh(&model)),
            texture: object_texture(&model).map(Arc::new),
            model: Arc::new(model),
            plan: Arc::new(plan),
            superquadrics,
            seconds: t0.elapsed().as_secs_f64(),
        })
    }

    /// Opens a mesh file, or the embedded default mug when `path` is None.
    pub fn open(path: Option<&Path>) -> Result<Self, AppError> {
        let t0 = Instant::now();
        match path {
            Some(p) => {
                let name = p.file_stem().map_or("object".into(), |s| s.to_string_lossy().to_string());
                let name = if name == "textured" {
                    // YCB files are all `textured.obj`: the folder names the object.
                    p.parent().and_then(|d| d.file_name()).map_or(name, |d| d.to_string_lossy().to_string())
                } else {
                    name
                };
                let model = ObjectModel::load(p, &LoadOptions::default())
                    .map_err(|e| AppError::Open { name: p.display().to_string(), source: e.into() })?;
                Self::from_model(&name, model, Some(p.to_path_buf()), t0)
            }
            None => {
                let model = default_object::default_model(&LoadOptions::default())
                    .map_err(|e| AppError::Open { name: "the default mug".into(), source: e.into() })?;
                Self::from_model("default mug", model, None, t0)
            }
        }
    }

    /// Opens object `name` from a database: its stored mesh (in metres) and texture.
    pub fn from_store(store: &Store, path: &Path, name: &str) -> Result<Self, AppError> {
        let t0 = Instant::now();
        let err = |source: Box<dyn std::error::Error + Send + Sync>| AppError::Store {
            path: path.to_path_buf(),
            source,
        };
        let record = store.object(name).map_err(|e| err(e.into()))?;
        let opts = LoadOptions {
            units: Some(Units::M),
            mass: Some(record.mass),
            // Spread as `db add` spread it (a table name; an older or foreign name: the default).
            material: record
                .material
                .as_deref()
                .and_then(|m| semgrasp_core::semantics::material::material(m).ok()),
            decode_texture: false,
            ..Default::default()
        };
        let label = PathBuf::from(format!("{}#{name}", path.display()));
        let mut model = ObjectModel::from_mesh(
            record.source.clone(),
            record.mesh,
            &label,
            &opts,
            None,
            None,
            Vec::new(),
            t0,
        )
        .map_err(|e| err(e.into()))?;
        model.material = record.material.clone();
        if let Some((file, bytes)) = &record.texture {
            let image = image::load_from_memory(bytes).map_err(|e| AppError::Texture {
                name: name.to_string(),
                file: file.clone(),
                source: e,
            })?;
            model.texture = Some(Texture { path: None, image: image.to_rgba8() });
        }
        Self::from_model(name, model, None, t0)
    }
}

/// The hands of a setting with their render meshes.
#[derive(Debug, Clone)]
pub struct HandSet {
    /// (hand family, side) they were made for.
    pub key: (String, SideChoice),
    /// Prepared hands.
    pub hands: Vec<PlanHand>,
    /// Their tessellated links, in the same order.
    pub meshes: Vec<Arc<HandMeshes>>,
}

impl HandSet {
    /// Loads `settings.hand` for `settings.side` (`sah` → `sah_left`, `sah_right`).
    pub fn load(settings: &PlanSettings, assets: &Assets) -> Result<HandSet, AppError> {
        let sides: &[&str] = match settings.side {
            SideChoice::Right => &["right"],
            SideChoice::Left => &["left"],
            SideChoice::Both => &["left", "right"],
        };
        let known: Vec<String> = builtin::builtin()
            .map_err(|e| AppError::Hand { name: settings.hand.clone(), source: e.into() })?
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        let names: Vec<String> =
            sides.iter().map(|s| format!("{}_{s}", settings.hand)).filter(|n| known.contains(n)).collect();
        let names = if names.len() == sides.len() { names } else { vec![settings.hand.clone()] };
        let mut hands = Vec::new();
        for n in &names {
            let hand = builtin::load(n, &Default::default())
                .map_err(|e| AppError::Hand { name: n.clone(), source: e.into() })?;
            hands
                .push(PlanHand::new(hand).map_err(|e| AppError::Hand { name: n.clone(), source: e.into() })?);
        }
        let meshes = hands.iter().map(|h| Arc::new(HandMeshes::new(&h.hand, assets))).collect();
        Ok(HandSet { key: (settings.hand.clone(), settings.side), hands, meshes })
    }
}

//! `semgrasp db add|list|show|export|remove`: the object database from the command line.
//!
//! In: a database file (`--db`), mesh files, annotation files, object names. Out: objects
//! added (mesh, texture, derived properties, superquadrics, annotations) or removed, listings,
//! and the JSON export of an object with its grasps (`docs/database.md`).

use super::db_export::export;
use anyhow::{Context, bail};
use semgrasp_core::semantics::annotation;
use semgrasp_store::Store;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Subcommand)]
pub enum DbCommand {
    /// Add an object (mesh, texture, derived properties, superquadrics, annotations).
    Add {
        /// The mesh file.
        mesh: PathBuf,
        /// The database file (created if missing).
        #[arg(long)]
        db: PathBuf,
        /// Its name (default: the file's stem, or its folder's name for `textured.obj` and the like).
        #[arg(long)]
        name: Option<String>,
        /// Mass in kg (default: the file's, else the material's: density × volume, or a shell's
        /// wall × area).
        #[arg(long)]
        mass: Option<f64>,
        /// What the object is made of, from the material table (docs/conventions.md, "Mass"):
        /// its friction and how its mass is spread (default: the file's, else filled).
        #[arg(long)]
        material: Option<String>,
        /// The teacher's primitives (`docs/cli.md`).
        #[arg(long)]
        annotations: Option<PathBuf>,
    },
    /// List the objects.
    List {
        /// The database file.
        #[arg(long)]
        db: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Show one object.
    Show {
        /// Its name.
        name: String,
        /// The database file.
        #[arg(long)]
        db: PathBuf,
    },
    /// Export one object, its annotations and grasps.
    Export {
        /// Its name.
        name: String,
        /// The database file.
        #[arg(long)]
        db: PathBuf,
        /// The format.
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
    },
    /// List the tasks `query --task` knows; `--set FILE` adds or replaces those of a task file,
    /// `--remove NAME` removes one.
    Tasks {
        /// The database file.
        #[arg(long)]
        db: PathBuf,
        /// A task file, `{"tasks": [{"name", "avoid": [tags], "touch": [tags]}]}`.
        #[arg(long)]
        set: Option<PathBuf>,
        /// Tasks to remove.
        #[arg(long, value_delimiter = ',')]
        remove: Vec<String>,
        /// Print JSON (a task file).
        #[arg(long)]
        json: bool,
    },
    /// Replace an object's annotations (primitives and stable planes) with an annotation file's.
    Annotate {
        /// Its name.
        name: String,
        /// The database file.
        #[arg(long)]
        db: PathBuf,
        /// The annotation file (`docs/cli.md`).
        #[arg(long)]
        annotations: PathBuf,
    },
    /// Merge databases (a dataset's shards) into one, atomically: every shard integrity-checked
    /// first, objects with their runs and grasps copied as stored, an object already in the
    /// output with the same content and run skipped, a conflict or duplicate an error.
    Merge {
        /// The shards, in order.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The output database (created, or merged into).
        #[arg(long)]
        db: PathBuf,
    },
    /// Remove an object with its annotations and grasps.
    Remove {
        /// Its name.
        name: String,
        /// The database file.
        #[arg(long)]
        db: PathBuf,
    },
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Format {
    /// Everything about the object.
    Json,
    /// Its annotation file: primitives and the teacher's stable planes.
    Annotations,
}

/// The default name of an object file.
pub fn default_name(mesh: &Path) -> String {
    let stem = mesh.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let generic = ["textured", "model", "mesh", "nontextured", "google_16k"];
    match mesh.parent().and_then(|p| p.file_name()) {
        Some(dir) if generic.contains(&stem.as_str()) => dir.to_string_lossy().into_owned(),
        _ => stem,
    }
}

fn open(db: &Path) -> anyhow::Result<Store> {
    Store::open(db).with_context(|| format!("database {}", db.display()))
}

fn open_read(db: &Path) -> anyhow::Result<Store> {
    Store::open_read_only(db).with_context(|| format!("database {}", db.display()))
}

pub fn run(cmd: &DbCommand) -> anyhow::Result<()> {
    match cmd {
        DbCommand::Merge { shards, db } => {
            let r = semgrasp_store::merge::merge(shards, db)?;
            println!(
                "merged {} shards into {}: {} objects added, {} already there, {} tasks added",
                shards.len(),
                db.display(),
                r.added.len(),
                r.already.len(),
                r.tasks
            );
        }
        DbCommand::Add { mesh, db, name, mass, material, annotations } => {
            if let Some(m) = mass.filter(|m| !(m.is_finite() && *m > 0.0)) {
                bail!("--mass must be a positive number of kg, not {m}");
            }
            // Everything that can fail on the input happens before the database is opened.
            let (model, d) = semgrasp_store::batch::prepare_mesh(mesh, *mass, material.as_deref())?;
            let (prims, planes) = match annotations {
                Some(p) => {
                    let f = annotation::load(p)?;
                    (f.primitives, super::planes::checked(&f.planes, &model, p)?)
                }
                None => (Vec::new(), Vec::new()),
            };
            let name = name.clone().unwrap_or_else(|| default_name(mesh));
            let mut store = open(db)?;
            store
                .add_object(&name, &model, mesh, Some(&d), &prims)
                .with_context(|| format!("adding {} to {}", mesh.display(), db.display()))?;
            if !planes.is_empty() {
                store
                    .set_manual_planes(&name, &planes)
                    .with_context(|| format!("adding the stable planes of {name} to {}", db.display()))?;
            }
            println!(
                "added {name}: {} triangles, {:.3} kg, {} stable planes ({} by hand), {} superquadrics, {} annotations",
                model.mesh.triangles.len(),
                model.properties.mass,
                model.properties.stable_planes.len() + planes.iter().filter(|p| p.replaces.is_none()).count(),
                planes.len(),
                d.parts.len(),
                prims.len()
            );
        }
        DbCommand::Tasks { db, set, remove, json } => {
            // The file is read and checked before the database is opened.
            let new = set.as_ref().map(|p| super::query::load_tasks(p)).transpose()?;
            let mut store = if new.is_some() || !remove.is_empty() { open(db)? } else { open_read(db)? };
            if let Some(t) = &new {
                store.set_tasks(t).with_context(|| format!("setting the tasks in {}", db.display()))?;
            }
            for name in remove {
                if !store.remove_task(name)? {
                    bail!("database {}: no task {name:?} to remove", db.display());
                }
            }
            let tasks = store.tasks()?;
            if *json {
                let file = semgrasp_core::grasp::query::tasks::TaskFile { tasks };
                println!("{}", serde_json::to_string_pretty(&file)?);
            } else {
                for t in &tasks {
                    println!("{}: avoid [{}], touch [{}]", t.name, t.avoid.join(", "), t.touch.join(", "));
                }
            }
        }
        DbCommand::List { db, json } => {
            let store = open_read(db)?;
            let list = store.objects()?;
            if *json {
                let v: Vec<serde_json::Value> = list
                    .iter()
                    .map(|o| {
                        serde_json::json!({"name": o.name, "source": o.source, "mass": o.mass,
                            "triangles": o.triangles, "annotations": o.annotations, "grasps": o.grasps,
                            "updated": o.updated})
                    })
                    .collect();
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                for o in list {
                    println!(
                        "{}\t{} triangles\t{:.3} kg\t{} annotations\t{} grasps\t{}",
                        o.name, o.triangles, o.mass, o.annotations, o.grasps, o.source
                    );
                }
            }
        }
        DbCommand::Show { name, db } => {
            let store = open_read(db)?;
            let o = store.object(name)?;
            let g = store.grasps(name)?;
            println!("{}  ({})", o.name, o.source);
            println!(
                "  {} vertices, {} triangles, {} ({})",
                o.mesh.positions.len(),
                o.mesh.triangles.len(),
                o.units,
                o.unit_source
            );
            println!("  mass {:.4} kg, material {}", o.mass, o.material.as_deref().unwrap_or("-"));
            println!(
                "  texture {}",
                o.texture.as_ref().map_or("none".into(), |(n, b)| format!("{n} ({} bytes)", b.len()))
            );
            println!(
                "  {} stable planes ({} by hand), {} superquadrics",
                o.stable_planes()?.len(),
                o.manual_planes.len(),
                o.superquadrics.as_ref().map_or(0, |d| d.parts.len())
            );
            for a in &o.annotations {
                println!("  annotation {} ({:?}, tag {:?})", a.name, a.role, a.tag);
            }
            match g {
                Some((r, gs)) => println!(
                    "  {} grasps from a run of {} candidates ({} force closure) in {:.1} s, semgrasp {}",
                    gs.len(),
                    r.candidates,
                    r.force_closure,
                    r.seconds,
                    r.version
                ),
                None => println!("  not planned"),
            }
        }
        DbCommand::Export { name, db, format: Format::Annotations } => {
            let store = open_read(db)?;
            let o = store.object(name)?;
            println!(
                "{}",
                serde_json::to_string_pretty(&annotation::file_to_json(&o.annotations, &o.manual_planes))?
            );
        }
        DbCommand::Annotate { name, db, annotations } => {
            let f = annotation::load(annotations)?;
            if !db.exists() {
                bail!("database {}: no such file", db.display());
            }
            let mut store = open(db)?;
            // Checked against the stored object (nothing changes when one is refused), then the
            // primitives.
            store
                .set_manual_planes(name, &f.planes)
                .with_context(|| format!("{} into database {}", annotations.display(), db.display()))?;
            store
                .set_annotations(name, &f.primitives)
                .with_context(|| format!("database {}", db.display()))?;
            println!(
                "{name}: {} primitives, {} stable planes by hand (replan with plan --db to use them)",
                f.primitives.len(),
                f.planes.len()
            );
        }
        DbCommand::Export { name, db, format: Format::Json } => {
            let store = open_read(db)?;
            let o = store.object(name)?;
            let g = store.grasps(name)?;
            println!("{}", serde_json::to_string_pretty(&export(&o, g.as_ref())?)?);
        }
        DbCommand::Remove { name, db } => {
            let mut store = open(db)?;
            store.remove_object(name)?;
            println!("removed {name}");
        }
    }
    Ok(())
}

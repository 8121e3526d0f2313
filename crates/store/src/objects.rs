//! Objects and their annotations in the database.
//!
//! In: an [`ObjectModel`] with its source file, decomposition and annotations. Out: rows in
//! `objects` and `annotations`, and [`ObjectRecord`]s read back (mesh, texture bytes, derived
//! properties, superquadrics, annotations), bit-exact.

use super::codec::{f32s, f64s, hash, to_f32s, to_f64s, to_u32s, u32s};
use super::record::{DecompositionRecord, Properties, properties};
use super::{Store, StoreError, corrupt, now};
use nalgebra::Point3;
use rusqlite::{OptionalExtension, params};
use semgrasp_core::grasp::superquadric::Decomposition;
use semgrasp_core::semantics::annotation::{Annotation, PoseJson, Role};
use semgrasp_core::semantics::{Mesh, ObjectModel};
use std::path::Path;

/// One row of `db list`.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSummary {
    /// Name.
    pub name: String,
    /// Source file as given.
    pub source: String,
    /// kg.
    pub mass: f64,
    /// Triangles.
    pub triangles: usize,
    /// Annotations.
    pub annotations: usize,
    /// Grasps of its current run.
    pub grasps: usize,
    /// Last change (s since the epoch).
    pub updated: f64,
}

/// An object as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectRecord {
    /// Name.
    pub name: String,
    /// Source file as given.
    pub source: String,
    /// Content hash of the source file.
    pub source_hash: String,
    /// `m`, `cm`, `mm`.
    pub units: String,
    /// How the unit was chosen.
    pub unit_source: String,
    /// kg.
    pub mass: f64,
    /// Material, if known.
    pub material: Option<String>,
    /// The cleaned mesh in metres (positions, triangles, per-corner UVs and normals).
    pub mesh: Mesh,
    /// The texture file's name and bytes.
    pub texture: Option<(String, Vec<u8>)>,
    /// Derived properties.
    pub properties: Properties,
    /// Superquadric decomposition (split tree and parts), if decomposed.
    pub superquadrics: Option<DecompositionRecord>,
    /// The teacher's primitives.
    pub annotations: Vec<Annotation>,
    /// The teacher's stable planes (edits of computed ones and new ones).
    pub manual_planes: Vec<semgrasp_core::semantics::manual_plane::ManualPlane>,
    /// Created and last changed (s since the epoch).
    pub created: f64,
    /// Last change.
    pub updated: f64,
}

impl Store {
    /// Adds an object read from `source` (its bytes are hashed; its texture file's bytes are
    /// stored). Errors if the name is taken.
    pub fn add_object(
        &mut self,
        name: &str,
        model: &ObjectModel,
        source: &Path,
        decomposition: Option<&Decomposition>,
        annotations: &[Annotation],
    ) -> Result<i64, StoreError> {
        if name.is_empty() {
            return Err(StoreError::Invalid("an object needs a non-empty name".into()));
        }
        let read =
            |p: &Path| std::fs::read(p).map_err(|source| StoreError::Io { path: p.to_path_buf(), source });
        let bytes = read(source)?;
        let texture = match model.mesh.texture_path() {
            Some(t) => {
                Some((t.file_name().map_or("texture".into(), |n| n.to_string_lossy().into_owned()), read(t)?))
            }
            None => None,
        };
        let m = &model.mesh;
        let positions: Vec<f64> = m.positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
        let triangles: Vec<u32> = m.triangles.iter().flatten().copied().collect();
        let uvs: Vec<f32> = m.uvs.iter().flatten().copied().collect();
        let normals: Vec<f32> = m.normals.iter().flatten().copied().collect();
        let props = serde_json::to_string(&properties(model))
            .map_err(|source| StoreError::Json { what: "the object's properties", source })?;
        let sq = decomposition
            .map(|d| serde_json::to_string(&super::record::decomposition(d)))
            .transpose()
            .map_err(|source| StoreError::Json { what: "the decomposition", source })?;
        let t = now();
        let tx = self.conn.transaction()?;
        let exists: Option<i64> =
            tx.query_row("SELECT id FROM objects WHERE name = ?1", [name], |r| r.get(0)).optional()?;
        if exists.is_some() {
            return Err(StoreError::Exists(name.to_string()));
        }
        tx.execute(
            "INSERT INTO objects (name, source, source_hash, units, unit_source, mass, material, positions,
             triangles, uvs, normals, texture, texture_name, properties, superquadrics, created, updated)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?16)",
            params![
                name,
                source.display().to_string(),
                hash(&[&bytes]),
                model.units.name(),
                serde_json::to_value(model.unit_source).ok().and_then(|v| v.as_str().map(String::from)),
                model.properties.mass,
                model.material,
                f64s(&positions),
                u32s(&triangles),
                f32s(&uvs),
                f32s(&normals),
                texture.as_ref().map(|t| t.1.clone()),
                texture.as_ref().map(|t| t.0.clone()),
                props,
                sq,
                t
            ],
        )?;
        let id = tx.last_insert_rowid();
        write_annotations(&tx, id, annotations, t)?;
        tx.commit()?;
        Ok(id)
    }

    /// The object's id.
    pub fn object_id(&self, name: &str) -> Result<i64, StoreError> {
        self.conn
            .query_row("SELECT id FROM objects WHERE name = ?1", [name], |r| r.get(0))
            .optional()?
            .ok_or_else(|| StoreError::NoObject(name.to_string()))
    }

    /// The content hash of the object's source file (as `db add` stored it).
    pub fn object_source_hash(&self, name: &str) -> Result<String, StoreError> {
        self.conn
            .query_row("SELECT source_hash FROM objects WHERE name = ?1", [name], |r| r.get(0))
            .optional()?
            .ok_or_else(|| StoreError::NoObject(name.to_string()))
    }

    /// Every object, by name.
    pub fn objects(&self) -> Result<Vec<ObjectSummary>, StoreError> {
        let mut st = self.conn.prepare(
            "SELECT o.name, o.source, o.mass, length(o.triangles) / 12, o.updated,
               (SELECT count(*) FROM annotations a WHERE a.object_id = o.id),
               (SELECT count(*) FROM grasps g JOIN runs r ON g.run_id = r.id WHERE r.object_id = o.id)
             FROM objects o ORDER BY o.name",
        )?;
        let rows = st.query_map([], |r| {
            Ok(ObjectSummary {
                name: r.get(0)?,
                source: r.get(1)?,
                mass: r.get(2)?,
                triangles: r.get::<_, i64>(3)? as usize,
                updated: r.get(4)?,
                annotations: r.get::<_, i64>(5)? as usize,
                grasps: r.get::<_, i64>(6)? as usize,
            })
        })?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// One object, whole.
    pub fn object(&self, name: &str) -> Result<ObjectRecord, StoreError> {
        let id = self.object_id(name)?;
        #[expect(clippy::type_complexity, reason = "one row of the query, decoded in place")]
        let row: (String, String, String, String, f64, Option<String>, Vec<u8>, Vec<u8>, Vec<u8>, Vec<u8>) =
            self.conn.query_row(
                "SELECT source, source_hash, units, unit_source, mass, material, positions, triangles, uvs, normals
                 FROM objects WHERE id = ?1",
                [id],
                |r| {
                    Ok((
                        r.get(0)?,
                        r.get(1)?,
                        r.get(2)?,
                        r.get(3)?,
                        r.get(4)?,
                        r.get(5)?,
                        r.get(6)?,
                        r.get(7)?,
                        r.get(8)?,
                        r.get(9)?,
                    ))
                },
            )?;
        #[expect(clippy::type_complexity, reason = "one row of the query, decoded in place")]
        let (texture, texture_name, props, sq, created, updated): (
            Option<Vec<u8>>,
            Option<String>,
            String,
            Option<String>,
            f64,
            f64,
        ) = self.conn.query_row(
            "SELECT texture, texture_name, properties, superquadrics, created, updated FROM objects WHERE id = ?1",
            [id],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?)),
        )?;
        let p = to_f64s(&row.6, "positions")?;
        let t = to_u32s(&row.7, "triangles")?;
        let uv = to_f32s(&row.8, "uvs")?;
        let nr = to_f32s(&row.9, "normals")?;
        if p.len() % 3 != 0 || t.len() % 3 != 0 || uv.len() % 2 != 0 || nr.len() % 3 != 0 {
            return Err(StoreError::Corrupt(format!("object {name:?}: mesh arrays of the wrong length")));
        }
        if t.iter().any(|&i| i as usize >= p.len() / 3) {
            return Err(StoreError::Corrupt(format!(
                "object {name:?}: a triangle indexes past the vertices"
            )));
        }
        let mesh = Mesh {
            positions: p.chunks_exact(3).map(|c| Point3::new(c[0], c[1], c[2])).collect(),
            triangles: t.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            uvs: uv.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            normals: nr.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            ..Default::default()
        };
        Ok(ObjectRecord {
            name: name.to_string(),
            source: row.0,
            source_hash: row.1,
            units: row.2,
            unit_source: row.3,
            mass: row.4,
            material: row.5,
            mesh,
            texture: texture.map(|b| (texture_name.unwrap_or_else(|| "texture".into()), b)),
            properties: serde_json::from_str(&props).map_err(|e| corrupt("properties", e))?,
            superquadrics: sq
                .map(|s| serde_json::from_str(&s))
                .transpose()
                .map_err(|e| corrupt("superquadrics", e))?,
            annotations: self.annotations(name)?,
            manual_planes: self.manual_planes(name)?,
            created,
            updated,
        })
    }

    /// Gives an object the mass the teacher states (the app's object panel): the `mass` column
    /// and the stored properties' mass and inertia, scaled so that the body keeps its
    /// distribution (its centre of mass, stable planes and box are unchanged), `mass_source`
    /// `given`. Its grasps stay as planned: their run records the mass it planned for.
    pub fn set_mass(&mut self, name: &str, mass: f64) -> Result<(), StoreError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(StoreError::Invalid(format!(
                "object {name:?}: the mass {mass} is not a positive number of kg"
            )));
        }
        let id = self.object_id(name)?;
        let text: String =
            self.conn.query_row("SELECT properties FROM objects WHERE id = ?1", [id], |r| r.get(0))?;
        let mut p: Properties = serde_json::from_str(&text)
            .map_err(|e| StoreError::Corrupt(format!("object {name:?}: properties: {e}")))?;
        if !(p.mass.is_finite() && p.mass > 0.0) {
            return Err(StoreError::Corrupt(format!("object {name:?}: a stored mass of {}", p.mass)));
        }
        let scale = mass / p.mass;
        p.inertia = p.inertia.map(|row| row.map(|x| x * scale));
        p.mass = mass;
        p.mass_source = "given".into();
        let text =
            serde_json::to_string(&p).map_err(|source| StoreError::Json { what: "properties", source })?;
        let tx = self.conn.transaction()?;
        tx.execute(
            "UPDATE objects SET mass = ?2, properties = ?3, updated = ?4 WHERE id = ?1",
            params![id, mass, text, now()],
        )?;
        tx.commit()?;
        Ok(())
    }

    /// Removes an object with its annotations, runs and grasps.
    pub fn remove_object(&mut self, name: &str) -> Result<(), StoreError> {
        let id = self.object_id(name)?;
        let tx = self.conn.transaction()?;
        tx.execute("DELETE FROM objects WHERE id = ?1", [id])?;
        tx.commit()?;
        Ok(())
    }

    /// Replaces an object's annotations (one transaction; unchanged primitives keep their
    /// creation time).
    pub fn set_annotations(&mut self, name: &str, annotations: &[Annotation]) -> Result<(), StoreError> {
        let id = self.object_id(name)?;
        let t = now();
        let tx = self.conn.transaction()?;
        write_annotations(&tx, id, annotations, t)?;
        tx.execute("UPDATE objects SET updated = ?2 WHERE id = ?1", params![id, t])?;
        tx.commit()?;
        Ok(())
    }

    /// An object's annotations, in insertion order.
    pub fn annotations(&self, name: &str) -> Result<Vec<Annotation>, StoreError> {
        let id = self.object_id(name)?;
        let mut st = self.conn.prepare(
            "SELECT name, shape, pose, role, tag FROM annotations WHERE object_id = ?1 ORDER BY id",
        )?;
        let rows = st.query_map([id], |r| {
            Ok((
                r.get::<_, String>(0)?,
                r.get::<_, String>(1)?,
                r.get::<_, String>(2)?,
                r.get::<_, String>(3)?,
                r.get::<_, String>(4)?,
            ))
        })?;
        let mut out = Vec::new();
        for row in rows {
            let (n, shape, pose, role, tag) = row?;
            let pose: PoseJson = serde_json::from_str(&pose).map_err(|e| corrupt("annotations.pose", e))?;
            out.push(Annotation {
                shape: serde_json::from_str(&shape).map_err(|e| corrupt("annotations.shape", e))?,
                pose: pose.to_isometry().map_err(|e| corrupt("annotations.pose", e))?,
                role: serde_json::from_value(serde_json::Value::String(role))
                    .map_err(|e| corrupt("annotations.role", e))?,
                name: n,
                tag,
            });
        }
        Ok(out)
    }
}

fn write_annotations(
    tx: &rusqlite::Transaction,
    id: i64,
    a: &[Annotation],
    t: f64,
) -> Result<(), StoreError> {
    let old: Vec<(String, String, String, String, String, f64)> = {
        let mut st =
            tx.prepare("SELECT name, shape, pose, role, tag, created FROM annotations WHERE object_id = ?1")?;
        let rows =
            st.query_map([id], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get(5)?)))?;
        rows.collect::<Result<_, _>>()?
    };
    tx.execute("DELETE FROM annotations WHERE object_id = ?1", [id])?;
    for x in a {
        x.shape.validate().map_err(|e| StoreError::Invalid(format!("annotation {:?}: {e}", x.name)))?;
        let shape = serde_json::to_string(&x.shape)
            .map_err(|source| StoreError::Json { what: "an annotation's shape", source })?;
        let pose = serde_json::to_string(&PoseJson::from_isometry(&x.pose))
            .map_err(|source| StoreError::Json { what: "an annotation's pose", source })?;
        let role = match x.role {
            Role::Obstacle => "obstacle",
            Role::MustTouch => "must_touch",
        };
        let same =
            old.iter().find(|o| o.0 == x.name && o.1 == shape && o.2 == pose && o.3 == role && o.4 == x.tag);
        let created = same.map_or(t, |o| o.5);
        let updated = if same.is_some() { created } else { t };
        tx.execute(
            "INSERT INTO annotations (object_id, name, shape, pose, role, tag, created, updated)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
            params![id, x.name, shape, pose, role, x.tag, created, updated],
        )?;
    }
    Ok(())
}

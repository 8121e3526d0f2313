//! The teacher's stable planes in the database (schema v4 `manual_planes`).
//!
//! In: [`ManualPlane`]s for a stored object, checked against its stored hull and centre of mass
//! (each must support the hull; an edit must name a computed plane). Out: the rows, the planes
//! read back bit-exact, and the object's effective stable planes ([`ObjectRecord::stable_planes`]):
//! the computed ones with edits in place, then the new ones, the indices its grasps' feasible
//! planes, `query --pose stable:K` and `--regrasp` use.

use super::record::PlaneRecord;
use super::{ObjectRecord, Store, StoreError, corrupt, now};
use nalgebra::{Point3, Vector3};
use rusqlite::params;
use semgrasp_core::semantics::manual_plane::{self, ManualPlane};
use semgrasp_core::semantics::stable::{PlaneKind, StablePlane};

/// A stored plane record as the core's stable plane.
pub fn to_stable(s: &PlaneRecord) -> StablePlane {
    StablePlane {
        kind: if s.kind == "rolling" { PlaneKind::Rolling } else { PlaneKind::Facet },
        normal: Vector3::from(s.normal),
        point: Point3::from(s.point),
        probability: s.probability,
        margin: s.margin,
        axis: s.axis.map(Vector3::from),
        members: s.members,
        first_triangle: 0,
    }
}

fn to_record(s: &StablePlane) -> PlaneRecord {
    PlaneRecord {
        kind: if s.kind == PlaneKind::Rolling { "rolling" } else { "facet" }.into(),
        normal: s.normal.into(),
        point: s.point.into(),
        probability: s.probability,
        margin: s.margin,
        axis: s.axis.map(Into::into),
        members: s.members,
    }
}

impl ObjectRecord {
    /// The computed stable planes with the teacher's edits in place, then the teacher's new
    /// ones (`semgrasp_core::semantics::manual_plane::effective`).
    pub fn stable_planes(&self) -> Result<Vec<PlaneRecord>, StoreError> {
        let computed: Vec<StablePlane> = self.properties.stable_planes.iter().map(to_stable).collect();
        let all = manual_plane::effective(&computed, &self.manual_planes)
            .map_err(|e| StoreError::Invalid(format!("object {}: manual stable planes: {e}", self.name)))?;
        Ok(all
            .iter()
            .enumerate()
            .map(|(k, s)| match self.properties.stable_planes.get(k) {
                // Unedited computed planes come back exactly as stored.
                Some(r) if to_stable(r) == *s => r.clone(),
                _ => to_record(s),
            })
            .collect())
    }
}

impl Store {
    /// Replaces an object's manual stable planes (one transaction), each checked against the
    /// stored hull: it must support it (within 1 mm; then put exactly on it), and an edit must
    /// name a computed plane, at most once.
    pub fn set_manual_planes(&mut self, name: &str, planes: &[ManualPlane]) -> Result<(), StoreError> {
        let id = self.object_id(name)?;
        let props: String =
            self.conn.query_row("SELECT properties FROM objects WHERE id = ?1", [id], |r| r.get(0))?;
        let props: super::record::Properties =
            serde_json::from_str(&props).map_err(|e| corrupt("properties", e))?;
        let hull: Vec<Point3<f64>> = props.hull_vertices.iter().map(|v| Point3::from(*v)).collect();
        let computed: Vec<StablePlane> = props.stable_planes.iter().map(to_stable).collect();
        let checked =
            manual_plane::checked_all(planes, &computed, &hull, &Point3::from(props.center_of_mass))
                .map_err(|e| StoreError::Invalid(format!("object {name}: {e}")))?;
        let t = now();
        let tx = self.conn.transaction()?;
        tx.execute("DELETE FROM manual_planes WHERE object_id = ?1", [id])?;
        for p in &checked {
            let json = |v: [f64; 3]| {
                serde_json::to_string(&v)
                    .map_err(|source| StoreError::Json { what: "a stable plane", source })
            };
            tx.execute(
                "INSERT INTO manual_planes (object_id, name, normal, point, probability, replaces, created)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
                params![
                    id,
                    p.name,
                    json(p.normal.into())?,
                    json(p.point.into())?,
                    p.probability,
                    p.replaces.map(|k| k as i64),
                    t
                ],
            )?;
        }
        tx.execute("UPDATE objects SET updated = ?2 WHERE id = ?1", params![id, t])?;
        tx.commit()?;
        Ok(())
    }

    /// An object's manual stable planes, in the order they were given.
    pub fn manual_planes(&self, name: &str) -> Result<Vec<ManualPlane>, StoreError> {
        let id = self.object_id(name)?;
        let mut st = self.conn.prepare(
            "SELECT name, normal, point, probability, replaces FROM manual_planes WHERE object_id = ?1 ORDER BY id",
        )?;
        let rows = st.query_map([id], |r| {
            Ok((
                r.get::<_, String>(0)?,
                r.get::<_, String>(1)?,
                r.get::<_, String>(2)?,
                r.get::<_, Option<f64>>(3)?,
                r.get::<_, Option<i64>>(4)?,
            ))
        })?;
        let mut out = Vec::new();
        for row in rows {
            let (n, normal, point, probability, replaces) = row?;
            let normal: [f64; 3] =
                serde_json::from_str(&normal).map_err(|e| corrupt("manual_planes.normal", e))?;
            let point: [f64; 3] =
                serde_json::from_str(&point).map_err(|e| corrupt("manual_planes.point", e))?;
            let replaces = replaces
                .map(usize::try_from)
                .transpose()
                .map_err(|e| corrupt("manual_planes.replaces", e))?;
            out.push(ManualPlane {
                name: n,
                normal: Vector3::from(normal),
                point: Point3::from(point),
                probability,
                replaces,
            });
        }
        Ok(out)
    }
}

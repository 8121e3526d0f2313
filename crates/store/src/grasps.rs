//! Planner runs and grasps in the database.
//!
//! In: a planner run's parameters and counts, its hands (stored by [`super::hands`]) and its
//! grasps. Out: an object's grasp set replaced in
//! one transaction (a reader sees the old set or the new one, never a mix), and read back
//! bit-exact ([`StoredRun`], [`StoredGrasp`]).

use super::codec::{f64s, to_f64s};
use super::hands::{hand_files, hand_proxies, insert_hand};
use super::{Store, StoreError, corrupt, now};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rusqlite::{OptionalExtension, params};
use semgrasp_core::grasp::hand::{Hand, Side};
use semgrasp_core::grasp::planner::{Half, PlannedGrasp};
pub use semgrasp_core::grasp::stored::{StoredContact, StoredGrasp, StoredValidation};

/// A planner run as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredRun {
    /// Row id.
    pub id: i64,
    /// The options (JSON).
    pub params: serde_json::Value,
    /// Seed.
    pub seed: u64,
    /// semgrasp version that planned.
    pub version: String,
    /// The annotations it was planned under (annotation JSON).
    pub constraints: serde_json::Value,
    /// Start (s since the epoch).
    pub started: f64,
    /// Wall time (s).
    pub seconds: f64,
    /// Candidates evaluated.
    pub candidates: usize,
    /// Force-closure grasps found.
    pub force_closure: usize,
    /// Counts (JSON).
    pub stats: serde_json::Value,
}

impl StoredRun {
    /// The gravity (m/s², object frame) it planned under: its options' `gravity`, else the
    /// default `(0, 0, −9.81)`.
    pub fn gravity(&self) -> Vector3<f64> {
        self.params
            .get("gravity")
            .and_then(|g| serde_json::from_value::<[f64; 3]>(g.clone()).ok())
            .map_or(Vector3::new(0.0, 0.0, -9.81), Vector3::from)
    }
}

/// A new run's description.
#[derive(Debug, Clone)]
pub struct NewRun {
    /// Options (JSON).
    pub params: serde_json::Value,
    /// Seed.
    pub seed: u64,
    /// Annotations planned under (annotation JSON).
    pub constraints: serde_json::Value,
    /// Start.
    pub started: f64,
    /// Wall time.
    pub seconds: f64,
    /// Candidates.
    pub candidates: usize,
    /// Force closure.
    pub force_closure: usize,
    /// Counts (JSON).
    pub stats: serde_json::Value,
}

/// Translation then quaternion `[w, x, y, z]`: decodes to the same isometry, bit for bit.
fn pose(p: &Isometry3<f64>) -> Vec<u8> {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    f64s(&[t.x, t.y, t.z, q.w, q.i, q.j, q.k])
}

fn to_pose(b: &[u8], column: &str) -> Result<Isometry3<f64>, StoreError> {
    let v = to_f64s(b, column)?;
    if v.len() != 7 {
        return Err(StoreError::Corrupt(format!("column {column}: {} numbers, not 7", v.len())));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::new_unchecked(Quaternion::new(v[3], v[4], v[5], v[6])),
    ))
}

impl Store {
    /// Replaces the object's grasp set with a new run's, in one transaction.
    pub fn replace_grasps(
        &mut self,
        object: &str,
        run: &NewRun,
        hands: &[&Hand],
        grasps: &[PlannedGrasp],
    ) -> Result<i64, StoreError> {
        let oid = self.object_id(object)?;
        let files: Vec<Vec<(String, Vec<u8>)>> =
            hands.iter().map(|h| hand_files(h)).collect::<Result<_, _>>()?;
        let proxies: Vec<Option<(String, Vec<u8>)>> = hands.iter().map(|h| hand_proxies(h)).collect();
        let tx = self.conn.transaction()?;
        let hand_ids: Vec<i64> = hands
            .iter()
            .zip(&files)
            .zip(&proxies)
            .map(|((h, f), p)| insert_hand(&tx, h, f, p.as_ref()))
            .collect::<Result<_, _>>()?;
        tx.execute("DELETE FROM runs WHERE object_id = ?1", [oid])?;
        tx.execute(
            "INSERT INTO runs (object_id, params, seed, version, constraints, started, seconds, candidates,
             force_closure, stats) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
            params![
                oid,
                run.params.to_string(),
                run.seed as i64,
                env!("CARGO_PKG_VERSION"),
                run.constraints.to_string(),
                run.started,
                run.seconds,
                run.candidates as i64,
                run.force_closure as i64,
                run.stats.to_string()
            ],
        )?;
        let rid = tx.last_insert_rowid();
        {
            let mut g_st = tx.prepare(
                "INSERT INTO grasps (run_id, hand_id, rank, side, half, preshape, palm_pose, start_pose, start_dofs,
                 approach, dofs, theta_ref, torques, forces, epsilon, epsilon_upper, volume, stable_planes,
                 regrasp_pairs, resisted_force, resisted_torque, planned_disturbance, rest, plane_grips) VALUES (?1,
                 ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23,
                 ?24)",
            )?;
            let mut c_st = tx.prepare(
                "INSERT INTO contacts (grasp_id, k, point, normal, link) VALUES (?1, ?2, ?3, ?4, ?5)",
            )?;
            for (rank, g) in grasps.iter().enumerate() {
                let hand = hands.get(g.hand).ok_or_else(|| {
                    StoreError::Invalid(format!("grasp {rank} names hand {} of {}", g.hand, hands.len()))
                })?;
                let half = g.half.map(Half::name);
                let forces: Vec<f64> = g.forces.iter().flatten().copied().collect();
                let a = g.approach;
                g_st.execute(params![
                    rid,
                    hand_ids[g.hand],
                    rank as i64,
                    g.side.name(),
                    half,
                    g.preshape,
                    pose(&g.palm_pose),
                    pose(&g.start_pose),
                    f64s(&g.start_dofs),
                    f64s(&[a.x, a.y, a.z]),
                    f64s(&g.dofs),
                    f64s(&g.theta_ref),
                    f64s(&g.torques),
                    f64s(&forces),
                    g.epsilon,
                    g.epsilon_upper,
                    g.volume,
                    serde_json::to_string(&g.stable_planes).unwrap_or_default(),
                    serde_json::to_string(&g.regrasp_pairs).unwrap_or_default(),
                    g.resisted_force,
                    g.resisted_torque,
                    g.planned_disturbance,
                    g.rest.map(|r| serde_json::json!([r.0, r.1]).to_string()),
                    serde_json::to_string(&g.plane_grips)
                        .map_err(|source| StoreError::Json { what: "a grasp's plane grips", source })?,
                ])?;
                let gid = tx.last_insert_rowid();
                for (k, c) in g.contacts.iter().enumerate() {
                    let link = hand.links.get(c.link).map(|l| l.name.clone()).unwrap_or_default();
                    c_st.execute(params![
                        gid,
                        k as i64,
                        f64s(&[c.point.x, c.point.y, c.point.z]),
                        f64s(&[c.normal.x, c.normal.y, c.normal.z]),
                        link
                    ])?;
                }
            }
        }
        tx.execute("UPDATE objects SET updated = ?2 WHERE id = ?1", params![oid, now()])?;
        tx.commit()?;
        Ok(rid)
    }

    /// Stores the physics check of grasp `rank` of the object's current run (the JSON of
    /// `semgrasp validate`: `hold` and `push` with `passed`), replacing any earlier one.
    pub fn set_validation(
        &mut self,
        object: &str,
        rank: usize,
        json: &serde_json::Value,
    ) -> Result<(), StoreError> {
        if StoredValidation::from_json(json.clone()).is_none() {
            return Err(StoreError::Invalid("a validation needs hold.passed and push.passed".into()));
        }
        let oid = self.object_id(object)?;
        let n = self.conn.execute(
            "UPDATE grasps SET validation = ?3 WHERE rank = ?2 AND run_id =
             (SELECT id FROM runs WHERE object_id = ?1 ORDER BY id DESC LIMIT 1)",
            params![oid, rank as i64, json.to_string()],
        )?;
        if n == 0 {
            return Err(StoreError::Invalid(format!("object {object} has no grasp of rank {rank}")));
        }
        Ok(())
    }

    /// The object's current run and its grasps, best first (`None` if never planned).
    pub fn grasps(&self, object: &str) -> Result<Option<(StoredRun, Vec<StoredGrasp>)>, StoreError> {
        let oid = self.object_id(object)?;
        let run = self
            .conn
            .query_row(
                "SELECT id, params, seed, version, constraints, started, seconds, candidates, force_closure, stats
                 FROM runs WHERE object_id = ?1 ORDER BY id DESC LIMIT 1",
                [oid],
                |r| {
                    Ok((
                        r.get::<_, i64>(0)?,
                        r.get::<_, String>(1)?,
                        r.get::<_, i64>(2)?,
                        r.get::<_, String>(3)?,
                        r.get::<_, String>(4)?,
                        r.get::<_, f64>(5)?,
                        r.get::<_, f64>(6)?,
                        r.get::<_, i64>(7)?,
                        r.get::<_, i64>(8)?,
                        r.get::<_, String>(9)?,
                    ))
                },
            )
            .optional()?;
        let Some(r) = run else { return Ok(None) };
        fn js<T: serde::de::DeserializeOwned>(s: &str, c: &str) -> Result<T, StoreError> {
            serde_json::from_str(s).map_err(|e| corrupt(c, e))
        }
        let run = StoredRun {
            id: r.0,
            params: js(&r.1, "runs.params")?,
            seed: r.2 as u64,
            version: r.3,
            constraints: js(&r.4, "runs.constraints")?,
            started: r.5,
            seconds: r.6,
            candidates: r.7 as usize,
            force_closure: r.8 as usize,
            stats: js(&r.9, "runs.stats")?,
        };
        let mut st = self.conn.prepare(
            "SELECT g.id, g.rank, h.name, h.hash, g.side, g.half, g.preshape, g.palm_pose, g.start_pose,
             g.start_dofs, g.approach, g.dofs, g.theta_ref, g.torques, g.forces, g.epsilon, g.epsilon_upper,
             g.volume, g.stable_planes, g.regrasp_pairs, g.resisted_force, g.resisted_torque,
             g.planned_disturbance, g.rest, g.validation, g.plane_grips
             FROM grasps g JOIN hands h ON g.hand_id = h.id WHERE g.run_id = ?1 ORDER BY g.rank",
        )?;
        let mut c_st =
            self.conn.prepare("SELECT point, normal, link FROM contacts WHERE grasp_id = ?1 ORDER BY k")?;
        let mut rows = st.query([run.id])?;
        let mut out = Vec::new();
        while let Some(row) = rows.next()? {
            let gid: i64 = row.get(0)?;
            let blob = |i: usize| row.get::<_, Vec<u8>>(i);
            let approach = to_f64s(&blob(10)?, "grasps.approach")?;
            if approach.len() != 3 {
                return Err(StoreError::Corrupt("column grasps.approach: not 3 numbers".into()));
            }
            let forces = to_f64s(&blob(14)?, "grasps.forces")?;
            let contacts = c_st
                .query_map([gid], |r| {
                    Ok((r.get::<_, Vec<u8>>(0)?, r.get::<_, Vec<u8>>(1)?, r.get::<_, String>(2)?))
                })?
                .map(|c| {
                    let (p, n, link) = c?;
                    let (p, n) = (to_f64s(&p, "contacts.point")?, to_f64s(&n, "contacts.normal")?);
                    if p.len() != 3 || n.len() != 3 {
                        return Err(StoreError::Corrupt(
                            "a contact's point or normal is not 3 numbers".into(),
                        ));
                    }
                    Ok(StoredContact {
                        point: Point3::new(p[0], p[1], p[2]),
                        normal: Vector3::new(n[0], n[1], n[2]),
                        link,
                    })
                })
                .collect::<Result<Vec<_>, StoreError>>()?;
            out.push(StoredGrasp {
                rank: row.get::<_, i64>(1)? as usize,
                hand: row.get(2)?,
                hand_hash: row.get(3)?,
                side: {
                    let s: String = row.get(4)?;
                    Side::from_name(&s)
                        .ok_or_else(|| corrupt("grasps.side", format!("unknown value {s:?}")))?
                },
                half: match row.get::<_, Option<String>>(5)? {
                    None => None,
                    Some(h) => Some(
                        Half::from_name(&h)
                            .ok_or_else(|| corrupt("grasps.half", format!("unknown value {h:?}")))?,
                    ),
                },
                preshape: row.get(6)?,
                palm_pose: to_pose(&blob(7)?, "grasps.palm_pose")?,
                start_pose: to_pose(&blob(8)?, "grasps.start_pose")?,
                start_dofs: to_f64s(&blob(9)?, "grasps.start_dofs")?,
                approach: Vector3::new(approach[0], approach[1], approach[2]),
                dofs: to_f64s(&blob(11)?, "grasps.dofs")?,
                theta_ref: to_f64s(&blob(12)?, "grasps.theta_ref")?,
                torques: to_f64s(&blob(13)?, "grasps.torques")?,
                forces: forces.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
                contacts,
                epsilon: row.get(15)?,
                epsilon_upper: row.get(16)?,
                volume: row.get(17)?,
                stable_planes: js(&row.get::<_, String>(18)?, "grasps.stable_planes")?,
                regrasp_pairs: js(&row.get::<_, String>(19)?, "grasps.regrasp_pairs")?,
                resisted_force: row.get(20)?,
                resisted_torque: row.get(21)?,
                planned_disturbance: row.get(22)?,
                rest: match row.get::<_, Option<String>>(23)? {
                    None => None,
                    Some(s) => Some(js::<(usize, f64)>(&s, "grasps.rest")?),
                },
                validation: match row.get::<_, Option<String>>(24)? {
                    None => None,
                    Some(s) => Some(
                        StoredValidation::from_json(js(&s, "grasps.validation")?)
                            .ok_or_else(|| corrupt("grasps.validation", "no hold/push verdict"))?,
                    ),
                },
                plane_grips: js(&row.get::<_, String>(25)?, "grasps.plane_grips")?,
            });
        }
        Ok(Some((run, out)))
    }
}

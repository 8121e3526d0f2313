//! `semgrasp db merge SHARDS… --db OUT`: databases combined into one (the shards of a dataset
//! run, `semgrasp.batch`), atomically.
//!
//! In: shard files, in order, and the output file (which may exist). Out: the output holding
//! its own objects and every shard's, each object with its annotations, stable planes, current
//! run, grasps, contacts and hands exactly as stored (floats bit for bit, fingerprints kept), and
//! the union of the tasks; a [`Merged`] report. Every shard is checked first (a semgrasp
//! database of this schema that passes SQLite's integrity check); the merge is built in a
//! temporary file beside the output, checked again, and renamed over it, so the output is
//! either the old file or the complete new one. An object already in the output with the same
//! content and run is skipped (a merge can be repeated); the same name with other content, or
//! the same content under two names (by the source's content hash and mass), is an error
//! naming both shards.

use crate::{Store, StoreError};
use rusqlite::{Connection, OptionalExtension, params};
use std::path::{Path, PathBuf};

/// What a merge did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Merged {
    /// Objects copied in, in order.
    pub added: Vec<String>,
    /// Objects already in the output with the same content and run.
    pub already: Vec<String>,
    /// Tasks added.
    pub tasks: usize,
}

fn invalid(msg: String) -> StoreError {
    StoreError::Invalid(msg)
}

/// The tables a merge copies, each with its columns other than `id`, read once per merge.
struct Tables(Vec<(&'static str, Vec<String>)>);

impl Tables {
    fn read(c: &Connection) -> Result<Tables, StoreError> {
        let names =
            ["objects", "annotations", "manual_planes", "hands", "hand_files", "runs", "grasps", "contacts"];
        let mut out = Vec::with_capacity(names.len());
        for t in names {
            let mut st = c.prepare(&format!("PRAGMA main.table_info({t})"))?;
            let cols = st.query_map([], |r| r.get::<_, String>(1))?.collect::<Result<Vec<_>, _>>()?;
            out.push((t, cols.into_iter().filter(|c| c != "id").collect()));
        }
        Ok(Tables(out))
    }

    fn columns(&self, table: &str) -> Result<&[String], StoreError> {
        self.0
            .iter()
            .find(|(t, _)| *t == table)
            .map(|(_, c)| c.as_slice())
            .ok_or_else(|| invalid(format!("the merge does not know the table {table}")))
    }
}

/// Copies the rows of `shard.table` whose `key` is `old` into `main.table`, with the columns
/// in `set` given new values; returns (old id, new id) of each row (tables with an `id`).
/// The statements are the same for every row of a table, so SQLite prepares each once.
fn copy(
    c: &Connection,
    tables: &Tables,
    table: &str,
    key: &str,
    old: i64,
    set: &[(&str, i64)],
    has_id: bool,
) -> Result<Vec<(i64, i64)>, StoreError> {
    let cols = tables.columns(table)?;
    // ?1 is the row (or key); ?2… the new values of the `set` columns.
    let select = cols
        .iter()
        .map(|col| match set.iter().position(|(k, _)| k == col) {
            Some(j) => format!("?{}", j + 2),
            None => format!("\"{col}\""),
        })
        .collect::<Vec<_>>()
        .join(", ");
    let list = cols.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(", ");
    let args = |first: i64| std::iter::once(first).chain(set.iter().map(|(_, v)| *v));
    if !has_id {
        c.prepare_cached(&format!(
            "INSERT INTO main.{table} ({list}) SELECT {select} FROM shard.{table} WHERE \"{key}\" = ?1"
        ))?
        .execute(rusqlite::params_from_iter(args(old)))?;
        return Ok(Vec::new());
    }
    let ids: Vec<i64> = c
        .prepare_cached(&format!("SELECT id FROM shard.{table} WHERE \"{key}\" = ?1 ORDER BY id"))?
        .query_map([old], |r| r.get(0))?
        .collect::<Result<_, _>>()?;
    let mut out = Vec::with_capacity(ids.len());
    let mut st = c.prepare_cached(&format!(
        "INSERT INTO main.{table} ({list}) SELECT {select} FROM shard.{table} WHERE id = ?1"
    ))?;
    for id in ids {
        st.execute(rusqlite::params_from_iter(args(id)))?;
        out.push((id, c.last_insert_rowid()));
    }
    Ok(out)
}

/// [`copy`] of the one row `id` of `table`; its new id.
fn copy_one(
    c: &Connection,
    tables: &Tables,
    table: &str,
    id: i64,
    set: &[(&str, i64)],
) -> Result<i64, StoreError> {
    copy(c, tables, table, "id", id, set, true)?
        .first()
        .map(|&(_, new)| new)
        .ok_or_else(|| invalid(format!("row {id} of {table} vanished while it was copied")))
}

/// The fingerprint of an object's current run in `schema` (`main` or `shard`), if planned.
fn fingerprint(c: &Connection, schema: &str, object: i64) -> Result<Option<String>, StoreError> {
    let params: Option<String> = c
        .query_row(
            &format!("SELECT params FROM {schema}.runs WHERE object_id = ?1 ORDER BY id DESC LIMIT 1"),
            [object],
            |r| r.get(0),
        )
        .optional()?;
    Ok(params.and_then(|p| {
        serde_json::from_str::<serde_json::Value>(&p).ok()?.get("fingerprint")?.as_str().map(str::to_string)
    }))
}

/// Copies one shard's objects, hands and tasks into `main` (inside the caller's transaction).
fn merge_shard(
    c: &Connection,
    tables: &Tables,
    shard: &Path,
    origin: &mut Vec<(String, String, f64, PathBuf)>,
    report: &mut Merged,
) -> Result<(), StoreError> {
    let at = |e: StoreError| invalid(format!("{}: {e}", shard.display()));
    let objects: Vec<(i64, String, String, f64)> = c
        .prepare("SELECT id, name, source_hash, mass FROM shard.objects ORDER BY id")?
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))?
        .collect::<Result<_, _>>()?;
    for (old, name, hash, mass) in objects {
        // The same content (source bytes and mass) under another name is a duplicate.
        if let Some((other, _, _, from)) =
            origin.iter().find(|(n, h, m, _)| *h == hash && *m == mass && *n != name)
        {
            return Err(invalid(format!(
                "object {name} in {} is the same content as object {other} in {} (source hash {hash}, {mass} kg): \
                 a dataset lists one object twice",
                shard.display(),
                from.display()
            )));
        }
        let existing: Option<(i64, String, f64)> = c
            .query_row("SELECT id, source_hash, mass FROM main.objects WHERE name = ?1", [&name], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?))
            })
            .optional()?;
        if let Some((id, h, m)) = existing {
            let from = origin
                .iter()
                .find(|(n, ..)| *n == name)
                .map_or("the output".into(), |o| o.3.display().to_string());
            if h != hash || m != mass || fingerprint(c, "main", id)? != fingerprint(c, "shard", old)? {
                return Err(invalid(format!(
                    "object {name}: {} and {from} hold different objects or runs of that name",
                    shard.display()
                )));
            }
            report.already.push(name);
            continue;
        }
        origin.push((name.clone(), hash, mass, shard.to_path_buf()));
        let new = copy_one(c, tables, "objects", old, &[]).map_err(at)?;
        copy(c, tables, "annotations", "object_id", old, &[("object_id", new)], true).map_err(at)?;
        copy(c, tables, "manual_planes", "object_id", old, &[("object_id", new)], true).map_err(at)?;
        // Hands by content hash: one row each, shared by every object's grasps.
        let hands: Vec<(i64, String)> = c
            .prepare(
                "SELECT DISTINCT h.id, h.hash FROM shard.hands h JOIN shard.grasps g ON g.hand_id = h.id
                      JOIN shard.runs r ON g.run_id = r.id WHERE r.object_id = ?1 ORDER BY h.id",
            )?
            .query_map([old], |r| Ok((r.get(0)?, r.get(1)?)))?
            .collect::<Result<_, _>>()?;
        let mut hand_ids = Vec::new();
        for (hid, hhash) in hands {
            let mine: Option<i64> = c
                .query_row("SELECT id FROM main.hands WHERE hash = ?1", [&hhash], |r| r.get(0))
                .optional()?;
            let id = match mine {
                Some(id) => id,
                None => {
                    let id = copy_one(c, tables, "hands", hid, &[]).map_err(at)?;
                    copy(c, tables, "hand_files", "hand_id", hid, &[("hand_id", id)], false).map_err(at)?;
                    id
                }
            };
            hand_ids.push((hid, id));
        }
        for (run_old, run_new) in
            copy(c, tables, "runs", "object_id", old, &[("object_id", new)], true).map_err(at)?
        {
            let grasps: Vec<(i64, i64)> = c
                .prepare("SELECT id, hand_id FROM shard.grasps WHERE run_id = ?1 ORDER BY id")?
                .query_map([run_old], |r| Ok((r.get(0)?, r.get(1)?)))?
                .collect::<Result<_, _>>()?;
            for (g_old, h_old) in grasps {
                let h = hand_ids.iter().find(|(o, _)| *o == h_old).map(|(_, n)| *n).ok_or_else(|| {
                    invalid(format!("{}: grasp {g_old} names a hand that is not stored", shard.display()))
                })?;
                let g_new = copy_one(c, tables, "grasps", g_old, &[("run_id", run_new), ("hand_id", h)])
                    .map_err(at)?;
                copy(c, tables, "contacts", "grasp_id", g_old, &[("grasp_id", g_new)], false).map_err(at)?;
            }
        }
        report.added.push(name);
    }
    let tasks: Vec<(String, String, String)> = c
        .prepare("SELECT name, avoid, touch FROM shard.tasks ORDER BY name")?
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?
        .collect::<Result<_, _>>()?;
    for (name, avoid, touch) in tasks {
        let mine: Option<(String, String)> = c
            .query_row("SELECT avoid, touch FROM main.tasks WHERE name = ?1", [&name], |r| {
                Ok((r.get(0)?, r.get(1)?))
            })
            .optional()?;
        match mine {
            Some((a, t)) if a == avoid && t == touch => {}
            Some(_) => {
                return Err(invalid(format!(
                    "task {name}: {} defines it differently than the output",
                    shard.display()
                )));
            }
            None => {
                c.execute(
                    "INSERT INTO main.tasks (name, avoid, touch) VALUES (?1, ?2, ?3)",
                    params![name, avoid, touch],
                )?;
                report.tasks += 1;
            }
        }
    }
    Ok(())
}

/// `e` with the shard's path in front, unless it names it already.
fn named(shard: &Path, e: StoreError) -> StoreError {
    let path = shard.display().to_string();
    match e {
        StoreError::Corrupt(m) => StoreError::Corrupt(format!("{path}: {m}")),
        other if other.to_string().contains(&path) => other,
        other => invalid(format!("{path}: {other}")),
    }
}

/// Merges `shards` into `out` (see the module docs).
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<Merged, StoreError> {
    if shards.is_empty() {
        return Err(invalid("name at least one shard to merge".into()));
    }
    for s in shards {
        if s.canonicalize().ok().is_some_and(|a| out.canonicalize().ok().is_some_and(|b| a == b)) {
            return Err(invalid(format!("{}: a shard cannot be the output", s.display())));
        }
        let store = Store::open_read_only(s).map_err(|e| named(s, e))?;
        let check = store.integrity_check().map_err(|e| invalid(format!("{}: {e}", s.display())))?;
        if check != "ok" {
            return Err(StoreError::Corrupt(format!("{}: integrity check: {check}", s.display())));
        }
    }
    let dir = out.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = out.file_name().map_or("merged.db".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.merging{}", std::process::id()));
    let clean = |tmp: &Path| {
        for ext in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{}{ext}", tmp.display()));
        }
    };
    clean(&tmp);
    let result = (|| {
        if out.exists() {
            // A consistent copy of the output as it is (its WAL folded in).
            let existing = Store::open(out)?;
            existing.conn.execute("VACUUM main INTO ?1", [tmp.to_string_lossy().as_ref()])?;
        }
        let mut report = Merged::default();
        {
            let mut store = Store::open(&tmp)?;
            // Where each object came from: the output's own, then the shards'.
            let mut origin: Vec<(String, String, f64, PathBuf)> = store
                .conn
                .prepare("SELECT name, source_hash, mass FROM objects ORDER BY id")?
                .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, out.to_path_buf())))?
                .collect::<Result<_, _>>()?;
            let tables = Tables::read(&store.conn)?;
            // One transaction per shard (SQLite attaches outside transactions); the output
            // only changes at the rename below, so the merge is atomic as a whole.
            for s in shards {
                store.conn.execute(
                    "ATTACH DATABASE ?1 AS shard",
                    [format!("file:{}?mode=ro", crate::uri_path(s))],
                )?;
                let tx = store.conn.transaction()?;
                let r = merge_shard(&tx, &tables, s, &mut origin, &mut report);
                let r = r.and_then(|()| tx.commit().map_err(StoreError::from));
                store.conn.execute("DETACH DATABASE shard", [])?;
                r?;
            }
            let check = store.integrity_check()?;
            if check != "ok" {
                return Err(StoreError::Corrupt(format!("the merged database: integrity check: {check}")));
            }
            store.conn.execute_batch("PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE;")?;
        }
        std::fs::rename(&tmp, out).map_err(|source| StoreError::Io { path: out.to_path_buf(), source })?;
        Ok(report)
    })();
    if result.is_err() {
        clean(&tmp);
    }
    result.map_err(|e| match e {
        StoreError::Io { .. } | StoreError::Corrupt(_) | StoreError::Invalid(_) => e,
        other => invalid(format!("merging into {}: {other}", out.display())),
    })
}

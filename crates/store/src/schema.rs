//! The database schema, its version and its migrations (`docs/database.md`).
//!
//! In: an open connection. Out: a database at [`VERSION`], or an error when the file is not a
//! semgrasp database, comes from a newer semgrasp, or is corrupt. A file is marked by SQLite's
//! `application_id` ([`APPLICATION_ID`]) and versioned by `user_version`.

use super::StoreError;
use rusqlite::Connection;

/// `PRAGMA application_id` of a semgrasp database ("SGRP").
pub const APPLICATION_ID: i32 = 0x5347_5250;

/// The schema version this build writes.
pub const VERSION: i32 = 5;

/// Version 1.
const V1: &str = r#"
CREATE TABLE objects (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    source TEXT NOT NULL,
    source_hash TEXT NOT NULL,
    units TEXT NOT NULL,
    unit_source TEXT NOT NULL,
    mass REAL NOT NULL,
    material TEXT,
    positions BLOB NOT NULL,
    triangles BLOB NOT NULL,
    uvs BLOB NOT NULL,
    normals BLOB NOT NULL,
    texture BLOB,
    texture_name TEXT,
    properties TEXT NOT NULL,
    superquadrics TEXT,
    created REAL NOT NULL,
    updated REAL NOT NULL
) STRICT;
CREATE TABLE annotations (
    id INTEGER PRIMARY KEY,
    object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    shape TEXT NOT NULL,
    pose TEXT NOT NULL,
    role TEXT NOT NULL CHECK (role IN ('obstacle', 'must_touch')),
    tag TEXT NOT NULL,
    created REAL NOT NULL,
    updated REAL NOT NULL,
    UNIQUE (object_id, name)
) STRICT;
CREATE TABLE hands (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL,
    side TEXT NOT NULL,
    hash TEXT NOT NULL UNIQUE,
    entry TEXT NOT NULL
) STRICT;
CREATE TABLE hand_files (
    hand_id INTEGER NOT NULL REFERENCES hands(id) ON DELETE CASCADE,
    path TEXT NOT NULL,
    content BLOB NOT NULL,
    PRIMARY KEY (hand_id, path)
) STRICT;
CREATE TABLE runs (
    id INTEGER PRIMARY KEY,
    object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
    params TEXT NOT NULL,
    seed INTEGER NOT NULL,
    version TEXT NOT NULL,
    constraints TEXT NOT NULL,
    started REAL NOT NULL,
    seconds REAL NOT NULL,
    candidates INTEGER NOT NULL,
    force_closure INTEGER NOT NULL,
    stats TEXT NOT NULL
) STRICT;
CREATE TABLE grasps (
    id INTEGER PRIMARY KEY,
    run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
    hand_id INTEGER NOT NULL REFERENCES hands(id),
    rank INTEGER NOT NULL,
    side TEXT NOT NULL,
    half TEXT,
    preshape TEXT NOT NULL,
    palm_pose BLOB NOT NULL,
    start_pose BLOB NOT NULL,
    start_dofs BLOB NOT NULL,
    approach BLOB NOT NULL,
    dofs BLOB NOT NULL,
    theta_ref BLOB NOT NULL,
    torques BLOB NOT NULL,
    forces BLOB NOT NULL,
    epsilon REAL NOT NULL,
    epsilon_upper REAL NOT NULL,
    volume REAL NOT NULL,
    stable_planes TEXT NOT NULL,
    regrasp_pairs TEXT NOT NULL,
    UNIQUE (run_id, rank)
) STRICT;
CREATE TABLE contacts (
    grasp_id INTEGER NOT NULL REFERENCES grasps(id) ON DELETE CASCADE,
    k INTEGER NOT NULL,
    point BLOB NOT NULL,
    normal BLOB NOT NULL,
    link TEXT NOT NULL,
    PRIMARY KEY (grasp_id, k)
) STRICT;
CREATE INDEX grasps_by_run ON grasps(run_id, rank);
CREATE INDEX runs_by_object ON runs(object_id);
"#;

/// Version 2: each grasp's resisted disturbance, the resting pose it was planned for (JSON
/// `[plane, roll]`) and its physics check (JSON, `semgrasp validate`).
const V2: &str = r#"
ALTER TABLE grasps ADD COLUMN resisted_force REAL NOT NULL DEFAULT 0;
ALTER TABLE grasps ADD COLUMN resisted_torque REAL NOT NULL DEFAULT 0;
ALTER TABLE grasps ADD COLUMN planned_disturbance REAL NOT NULL DEFAULT 0;
ALTER TABLE grasps ADD COLUMN rest TEXT;
ALTER TABLE grasps ADD COLUMN validation TEXT;
"#;

/// Version 3: tasks as data (`semgrasp query --task`): name → JSON arrays of the primitive
/// tags to avoid and to touch, with the three the project ships.
const V3: &str = r#"
CREATE TABLE tasks (
    name TEXT PRIMARY KEY,
    avoid TEXT NOT NULL,
    touch TEXT NOT NULL
) STRICT;
INSERT INTO tasks (name, avoid, touch) VALUES
    ('pour', '["opening"]', '[]'),
    ('handover', '["handle"]', '[]'),
    ('place', '["fragile"]', '[]');
"#;

/// Version 4: stable planes the teacher modelled by hand (new planes and edits of computed
/// ones, `replaces` their index), in the annotation format's terms.
const V4: &str = r#"
CREATE TABLE manual_planes (
    id INTEGER PRIMARY KEY,
    object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    normal TEXT NOT NULL,
    point TEXT NOT NULL,
    probability REAL CHECK (probability IS NULL OR (probability >= 0 AND probability <= 1)),
    replaces INTEGER CHECK (replaces IS NULL OR replaces >= 0),
    created REAL NOT NULL,
    UNIQUE (object_id, name)
) STRICT;
"#;

/// Version 5: each grasp's grip per feasible stable plane, solved at plan time (JSON array of
/// `PlaneGrip`; empty for grasps planned without tables, and for those migrated).
const V5: &str = r#"
ALTER TABLE grasps ADD COLUMN plane_grips TEXT NOT NULL DEFAULT '[]';
"#;

/// Migrations: `MIGRATIONS[i]` takes version `i` to `i + 1`.
const MIGRATIONS: &[&str] = &[V1, V2, V3, V4, V5];

/// Checks the file and brings it to [`VERSION`] in one transaction.
pub fn prepare(conn: &mut Connection) -> Result<(), StoreError> {
    let app: i32 = conn.query_row("PRAGMA application_id", [], |r| r.get(0))?;
    let version: i32 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
    let tables: i64 = conn.query_row("SELECT count(*) FROM sqlite_schema", [], |r| r.get(0))?;
    if app != APPLICATION_ID && (app != 0 || tables > 0) {
        return Err(StoreError::Foreign(format!(
            "application_id {app:#x} is not semgrasp's ({APPLICATION_ID:#x}) and the file has {tables} schema entries"
        )));
    }
    if version > VERSION {
        return Err(StoreError::NewerSchema { found: version, supported: VERSION });
    }
    if version < VERSION {
        let tx = conn.transaction()?;
        for (v, sql) in MIGRATIONS.iter().enumerate().skip(usize::try_from(version).unwrap_or(0)) {
            tx.execute_batch(sql)?;
            tx.pragma_update(None, "user_version", v as i32 + 1)?;
        }
        tx.pragma_update(None, "application_id", APPLICATION_ID)?;
        tx.commit()?;
    }
    Ok(())
}

//! semgrasp-store, the object database: SQLite (bundled) holding objects, the teacher's annotations, hands,
//! planner runs and grasps, self-contained and portable to a robot (`docs/database.md`).
//!
//! In: object models, annotations, hands and planner results. Out: the same read back, with
//! bit-exact floats. Every multi-row write is one transaction; the file runs in WAL mode (a
//! reader can read while a writer writes) with foreign keys on. A foreign, corrupt or newer
//! file is an error before anything is written.

pub mod ask;
pub mod batch;
pub mod codec;
pub mod fingerprint;
pub mod grasps;
pub mod hands;
pub mod merge;
pub mod objects;
pub mod planes;
pub mod record;
pub mod schema;
pub mod tasks;

pub use grasps::{StoredGrasp, StoredRun};
pub use objects::{ObjectRecord, ObjectSummary};

use rusqlite::{Connection, OpenFlags};
use std::path::{Path, PathBuf};

/// A database that cannot be used, or a request it cannot answer.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// SQLite failed (the message names the statement's problem).
    #[error("database: {0}")]
    Sqlite(#[from] rusqlite::Error),
    /// Not a semgrasp database.
    #[error("not a semgrasp database: {0}")]
    Foreign(String),
    /// Written by a newer semgrasp.
    #[error("the database has schema version {found}; this semgrasp reads up to {supported}")]
    NewerSchema {
        /// Its version.
        found: i32,
        /// Ours.
        supported: i32,
    },
    /// A stored value that does not decode.
    #[error("corrupt database: {0}")]
    Corrupt(String),
    /// The file (or the folder SQLite keeps its write-ahead log beside it in) is not writable
    /// by this user, and the command writes.
    #[error("the database is read-only for this user ({0}); nothing was changed")]
    ReadOnly(String),
    /// The file cannot be opened for reading at all (permissions, a folder, ...).
    #[error("the database cannot be opened: {0}")]
    Access(String),
    /// No such object.
    #[error("no object named {0:?} in the database")]
    NoObject(String),
    /// The object exists already.
    #[error("an object named {0:?} is already in the database (remove it first)")]
    Exists(String),
    /// A value that cannot be stored.
    #[error("{0}")]
    Invalid(String),
    /// A value that does not encode as JSON.
    #[error("{what}: {source}")]
    Json {
        /// What was being encoded.
        what: &'static str,
        /// serde_json's error.
        source: serde_json::Error,
    },
    /// A stored hand that does not load.
    #[error("hand {hash}: {source}")]
    Hand {
        /// Its content hash.
        hash: String,
        /// Why.
        source: Box<semgrasp_core::grasp::hand::HandError>,
    },
    /// A stored hand whose collision view cannot be built.
    #[error("hand {hash}: {source}")]
    Body {
        /// Its content hash.
        hash: String,
        /// Why.
        source: Box<semgrasp_core::grasp::sim::SimError>,
    },
    /// A file that cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// An open database.
#[derive(Debug)]
pub struct Store {
    conn: Connection,
    path: PathBuf,
}

/// Seconds since the Unix epoch.
pub fn now() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

impl Store {
    /// Opens (creating it if missing) a database for reading and writing.
    ///
    /// ```
    /// use semgrasp_store::Store;
    /// let path = std::env::temp_dir().join(format!("semgrasp-doc-{}.db", std::process::id()));
    /// let store = Store::open(&path)?;
    /// assert_eq!(store.integrity_check()?, "ok");
    /// assert!(store.objects()?.is_empty());
    /// # drop(store);
    /// # for ext in ["", "-wal", "-shm"] { let _ = std::fs::remove_file(format!("{}{ext}", path.display())); }
    /// # Ok::<(), semgrasp_store::StoreError>(())
    /// ```
    pub fn open(path: &Path) -> Result<Store, StoreError> {
        let with = |e: StoreError| with_path(e, path);
        not_a_folder(path)?;
        let mut conn = Connection::open(path).map_err(|e| with(e.into()))?;
        conn.busy_timeout(std::time::Duration::from_secs(10)).map_err(|e| with(e.into()))?;
        // Check what the file is before anything is written to it.
        check_readable(&conn).map_err(with)?;
        // SQLite opens a file it may not write read-only without saying so; the first write
        // would fail deep inside a command.
        if conn.is_readonly(rusqlite::MAIN_DB).map_err(|e| with(e.into()))? {
            return Err(with(StoreError::ReadOnly(
                "the file or its folder is not writable: SQLite opened it read-only".into(),
            )));
        }
        schema::prepare(&mut conn).map_err(with)?;
        conn.pragma_update(None, "journal_mode", "WAL").map_err(|e| with(e.into()))?;
        conn.pragma_update(None, "foreign_keys", true).map_err(|e| with(e.into()))?;
        conn.pragma_update(None, "synchronous", "NORMAL").map_err(|e| with(e.into()))?;
        Ok(Store { conn, path: path.to_path_buf() })
    }

    /// Opens an existing database read-only (a missing file is an error).
    pub fn open_read_only(path: &Path) -> Result<Store, StoreError> {
        let with = |e: StoreError| with_path(e, path);
        if !path.exists() {
            return Err(StoreError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such database file"),
            });
        }
        not_a_folder(path)?;
        let mut conn = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY)
            .map_err(|e| with(e.into()))?;
        conn.busy_timeout(std::time::Duration::from_secs(10)).map_err(|e| with(e.into()))?;
        if let Err(e) = check_readable(&conn) {
            // A WAL database in a folder this user cannot write: SQLite cannot create the
            // shared-memory file a reader needs. Nobody can be writing it then either (a
            // writer needs the same folder), so it is read as an immutable file.
            if !matches!(e, StoreError::ReadOnly(_)) {
                return Err(with(e));
            }
            let uri = format!("file:{}?immutable=1", uri_path(path));
            conn = Connection::open_with_flags(
                uri,
                OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_URI,
            )
            .map_err(|e| with(e.into()))?;
            check_readable(&conn).map_err(with)?;
        }
        let app: i32 =
            conn.query_row("PRAGMA application_id", [], |r| r.get(0)).map_err(|e| with(e.into()))?;
        let version: i32 =
            conn.query_row("PRAGMA user_version", [], |r| r.get(0)).map_err(|e| with(e.into()))?;
        if app != schema::APPLICATION_ID {
            return Err(with(StoreError::Foreign(format!("application_id {app:#x}"))));
        }
        if version != schema::VERSION {
            return Err(with(if version > schema::VERSION {
                StoreError::NewerSchema { found: version, supported: schema::VERSION }
            } else {
                StoreError::Invalid(format!(
                    "schema version {version} needs migrating: open it for writing once"
                ))
            }));
        }
        Ok(Store { conn, path: path.to_path_buf() })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `PRAGMA integrity_check`: `ok`, or SQLite's list of problems.
    pub fn integrity_check(&self) -> Result<String, StoreError> {
        Ok(self.conn.query_row("PRAGMA integrity_check", [], |r| r.get(0))?)
    }
}

/// A stored value of `column` that does not decode, and why.
pub(crate) fn corrupt(column: &str, e: impl std::fmt::Display) -> StoreError {
    StoreError::Corrupt(format!("column {column}: {e}"))
}

/// A readable SQLite file (not a random file or a damaged header). Permission problems are
/// told apart from damage: they are not the file's fault.
fn check_readable(conn: &Connection) -> Result<(), StoreError> {
    use rusqlite::ErrorCode;
    conn.query_row("SELECT count(*) FROM sqlite_schema", [], |r| r.get::<_, i64>(0)).map(|_| ()).map_err(
        |e| match e.sqlite_error_code() {
            Some(ErrorCode::ReadOnly) => {
                StoreError::ReadOnly(format!("SQLite needs to write beside it: {e}"))
            }
            Some(ErrorCode::CannotOpen | ErrorCode::PermissionDenied | ErrorCode::SystemIoFailure) => {
                StoreError::Access(e.to_string())
            }
            _ => StoreError::Corrupt(format!("SQLite cannot read it: {e}")),
        },
    )
}

/// SQLite reports a folder as a disk I/O error; say what it is.
fn not_a_folder(path: &Path) -> Result<(), StoreError> {
    if path.is_dir() {
        return Err(StoreError::Access("it is a folder, not a database file".into()));
    }
    Ok(())
}

/// A path as the path part of an SQLite `file:` URI (`%`, `?` and `#` escaped).
fn uri_path(path: &Path) -> String {
    let text = path.to_string_lossy();
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '%' => out.push_str("%25"),
            '?' => out.push_str("%3f"),
            '#' => out.push_str("%23"),
            c => out.push(c),
        }
    }
    out
}

/// Errors keep their kind; the caller names the file (the CLI adds it as context).
fn with_path(e: StoreError, _path: &Path) -> StoreError {
    e
}

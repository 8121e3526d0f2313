//! Hands in the database: a hand's description files stored with it, so that a robot needs
//! only the database.
//!
//! In: a loaded [`Hand`] (its sidecar, description and link meshes on disk). Out: its files as
//! one self-contained tree (by content hash, once), with the proxies of its detailed pieces
//! beside them (under [`PROXY_DIR`], outside the hash: the description alone names the hand),
//! and the hand loaded back from the database's copies ([`Store::load_hand`],
//! [`Store::grasp_hands`]; [`Store::grasp_bodies`] with its collision view, the proxies read
//! from the stored file instead of built).

use super::codec::hash;
use super::{Store, StoreError};
use rusqlite::{OptionalExtension, params};
use semgrasp_core::grasp::hand::{Hand, Shape};
use semgrasp_core::grasp::sim::{HandBody, proxy_cache};
use semgrasp_core::grasp::stored::StoredGrasp;
use std::path::{Path, PathBuf};

/// `p` made absolute against the working folder, `.` and `..` removed lexically (symbolic
/// links are kept, as the hand loader saw them).
fn lexical(p: &Path) -> PathBuf {
    let p =
        if p.is_absolute() { p.to_path_buf() } else { std::env::current_dir().unwrap_or_default().join(p) };
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The relative path from folder `from` to `to` (both relative to one root).
fn relative(from: &Path, to: &Path) -> String {
    let (f, t): (Vec<_>, Vec<_>) = (from.components().collect(), to.components().collect());
    let same = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in same..f.len() {
        out.push("..");
    }
    for c in &t[same..] {
        out.push(c);
    }
    out.display().to_string()
}

/// The files that describe a hand: its description file (first), the URDF or GraspIt! XML a
/// sidecar names, and the link meshes, as (path relative to their deepest common folder,
/// bytes). A sidecar's `urdf` / `graspit` is rewritten to the stored description's relative
/// path, so the stored tree is self-contained (no `search:` references) and loads from wherever
/// it is restored.
pub fn hand_files(hand: &Hand) -> Result<Vec<(String, Vec<u8>)>, StoreError> {
    let entry = hand.sidecar.clone().unwrap_or_else(|| hand.source.clone());
    let mut paths = vec![entry.clone()];
    // The sidecar's description is the file the hand was loaded from (`hand.source`).
    let description = hand.sidecar.is_some().then(|| lexical(&hand.source));
    if let Some(d) = &description {
        paths.push(d.clone());
    }
    for l in &hand.links {
        for g in l.visuals.iter().chain(&l.collisions) {
            if let Shape::Mesh { file, .. } = &g.shape {
                paths.push(file.clone());
            }
        }
    }
    let mut abs: Vec<PathBuf> = Vec::new();
    for p in paths {
        let c = lexical(&p);
        if !abs.contains(&c) {
            abs.push(c);
        }
    }
    let mut common: PathBuf = abs[0].parent().map_or_else(PathBuf::new, Path::to_path_buf);
    while !abs.iter().all(|p| p.starts_with(&common)) {
        if !common.pop() {
            break;
        }
    }
    let rel = |p: &Path| p.strip_prefix(&common).map_or_else(|_| p.to_path_buf(), Path::to_path_buf);
    abs.iter()
        .enumerate()
        .map(|(i, p)| {
            let mut bytes = std::fs::read(p).map_err(|source| StoreError::Io { path: p.clone(), source })?;
            if i == 0
                && let Some(d) = &description
                && let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(&bytes)
            {
                let from = rel(p).parent().map_or_else(PathBuf::new, Path::to_path_buf);
                for key in ["urdf", "graspit"] {
                    if v.get(key).is_some() {
                        v[key] = relative(&from, &rel(d)).into();
                    }
                }
                bytes = serde_json::to_vec_pretty(&v).unwrap_or(bytes);
            }
            Ok((rel(p).display().to_string(), bytes))
        })
        .collect()
}

/// The folder of a stored hand's tree that holds its proxies' cache file.
pub const PROXY_DIR: &str = ".semgrasp-proxies";

/// The proxies' cache file of `hand` (read from, or built through, the default cache folder) as
/// a stored file: (path under [`PROXY_DIR`], bytes); `None` for a hand without a detailed piece
/// or one whose collision view cannot be built (it is not planned with).
pub fn hand_proxies(hand: &Hand) -> Option<(String, Vec<u8>)> {
    let body = HandBody::new(hand).ok()?;
    let (name, text) = proxy_cache::entry(&body.pieces(), proxy_cache::default_dir().as_deref())?;
    Some((format!("{PROXY_DIR}/{name}"), text.into_bytes()))
}

impl Store {
    /// Stores a hand (once per content hash) with its proxies; returns its id.
    pub fn add_hand(&mut self, hand: &Hand) -> Result<i64, StoreError> {
        let files = hand_files(hand)?;
        let proxies = hand_proxies(hand);
        let tx = self.conn.transaction()?;
        let id = insert_hand(&tx, hand, &files, proxies.as_ref())?;
        tx.commit()?;
        Ok(id)
    }
}

/// Inserts a hand's files (once per content hash, over `files`) and its proxies' file where
/// the stored hand lacks it (a hand stored before proxies were); returns its id.
pub(crate) fn insert_hand(
    tx: &rusqlite::Transaction,
    hand: &Hand,
    files: &[(String, Vec<u8>)],
    proxies: Option<&(String, Vec<u8>)>,
) -> Result<i64, StoreError> {
    let parts: Vec<&[u8]> = files.iter().flat_map(|(p, b)| [p.as_bytes(), b.as_slice()]).collect();
    let h = hash(&parts);
    let add_proxies = |id: i64| -> Result<i64, StoreError> {
        if let Some((p, b)) = proxies {
            tx.execute(
                "INSERT OR IGNORE INTO hand_files (hand_id, path, content) VALUES (?1, ?2, ?3)",
                params![id, p, b],
            )?;
        }
        Ok(id)
    };
    if let Some(id) = tx.query_row("SELECT id FROM hands WHERE hash = ?1", [&h], |r| r.get(0)).optional()? {
        return add_proxies(id);
    }
    let entry = files.first().map(|f| f.0.clone()).unwrap_or_default();
    tx.execute(
        "INSERT INTO hands (name, side, hash, entry) VALUES (?1, ?2, ?3, ?4)",
        params![hand.name, hand.side.name(), h, entry],
    )?;
    let id = tx.last_insert_rowid();
    for (p, b) in files {
        tx.execute("INSERT INTO hand_files (hand_id, path, content) VALUES (?1, ?2, ?3)", params![id, p, b])?;
    }
    add_proxies(id)
}

impl Store {
    /// The hands `grasps` name, each once (by content hash, in order of first use), loaded from
    /// the database's copies of their files (restored in a temporary folder, removed after).
    pub fn grasp_hands(&self, grasps: &[StoredGrasp]) -> Result<Vec<(String, Hand)>, StoreError> {
        each_hand(grasps, "hands", |hash, dir| self.load_hand(hash, dir))
    }

    /// [`Store::grasp_hands`] with each hand's collision view ([`Store::load_hand_body`]).
    pub fn grasp_bodies(&self, grasps: &[StoredGrasp]) -> Result<Vec<(String, Hand, HandBody)>, StoreError> {
        let bodies = each_hand(grasps, "bodies", |hash, dir| self.load_hand_body(hash, dir))?;
        Ok(bodies.into_iter().map(|(hash, (h, b))| (hash, h, b)).collect())
    }

    /// [`Store::load_hand`] with the hand's collision view, its proxies read from the database's
    /// file (restored with the hand's files under `dir`); built where the database has none
    /// (a hand stored before proxies were) or its file does not fit the pieces.
    pub fn load_hand_body(&self, hash: &str, dir: &Path) -> Result<(Hand, HandBody), StoreError> {
        let hand = self.load_hand(hash, dir)?;
        let cache = dir.join(hash).join(PROXY_DIR);
        let body = HandBody::with_proxy_cache(&hand, Some(&cache))
            .map_err(|e| StoreError::Body { hash: hash.to_string(), source: Box::new(e) })?;
        Ok((hand, body))
    }

    /// Restores a stored hand's files under `dir` and loads it, so a robot needs nothing but the
    /// database. A stored path that would leave `dir` (absolute, or with `..`) is an error.
    pub fn load_hand(&self, hash: &str, dir: &Path) -> Result<Hand, StoreError> {
        let (id, entry): (i64, String) = self
            .conn
            .query_row("SELECT id, entry FROM hands WHERE hash = ?1", [hash], |r| Ok((r.get(0)?, r.get(1)?)))
            .optional()?
            .ok_or_else(|| StoreError::Invalid(format!("no hand with hash {hash} in the database")))?;
        let root = dir.join(hash);
        let mut st = self.conn.prepare("SELECT path, content FROM hand_files WHERE hand_id = ?1")?;
        let files = st.query_map([id], |r| Ok((r.get::<_, String>(0)?, r.get::<_, Vec<u8>>(1)?)))?;
        for f in files {
            let (rel, bytes) = f?;
            let p = Path::new(&rel);
            if p.is_absolute() || p.components().any(|c| matches!(c, std::path::Component::ParentDir)) {
                return Err(StoreError::Invalid(format!(
                    "hand {hash}: stored file {rel} would be restored outside its folder"
                )));
            }
            let out = root.join(p);
            if let Some(parent) = out.parent() {
                std::fs::create_dir_all(parent)
                    .map_err(|source| StoreError::Io { path: parent.to_path_buf(), source })?;
            }
            std::fs::write(&out, bytes).map_err(|source| StoreError::Io { path: out.clone(), source })?;
        }
        semgrasp_core::grasp::hand::builtin::load(
            &root.join(&entry).display().to_string(),
            &Default::default(),
        )
        .map_err(|e| StoreError::Hand { hash: hash.to_string(), source: Box::new(e) })
    }
}

/// `load(hash, folder)` for each hand `grasps` name, once per content hash in order of first
/// use, the files restored in a temporary folder (`semgrasp-{what}-PID`) removed afterwards;
/// the first error ends it.
fn each_hand<T>(
    grasps: &[StoredGrasp],
    what: &str,
    load: impl Fn(&str, &Path) -> Result<T, StoreError>,
) -> Result<Vec<(String, T)>, StoreError> {
    let dir = std::env::temp_dir().join(format!("semgrasp-{what}-{}", std::process::id()));
    let mut out: Vec<(String, T)> = Vec::new();
    let mut loaded = Ok(());
    for g in grasps {
        if !out.iter().any(|(h, _)| *h == g.hand_hash) {
            match load(&g.hand_hash, &dir) {
                Ok(t) => out.push((g.hand_hash.clone(), t)),
                Err(e) => {
                    loaded = Err(e);
                    break;
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    loaded.map(|()| out)
}

//! The project's own assets, embedded in the library at build time (`assets/` at the
//! workspace root: the Schunk Anthropomorphic Hand the project authors, with its meshes, and the
//! sidecars of the built-in hands), so a binary copied to a robot needs no checkout.
//!
//! In: nothing (or `$SEMGRASP_ASSETS`, a folder that replaces the embedded copy, for editing
//! assets without rebuilding). Out: the folder holding them. The hand loaders read files by
//! path, so the embedded files are written once to a per-content folder in the user's cache
//! (`$SEMGRASP_CACHE`, else `$XDG_CACHE_HOME/semgrasp`, `~/.cache/semgrasp`, or the system's
//! temporary folder), atomically: a folder that exists is complete.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Every embedded file as (path relative to `assets/`, contents), sorted by path.
pub static FILES: &[(&str, &[u8])] = include!(concat!(env!("OUT_DIR"), "/assets.rs"));

/// The embedded assets could not be written out.
#[derive(Debug, thiserror::Error)]
#[error("cannot write the embedded assets to {}: {source}", path.display())]
pub struct AssetsError {
    /// The folder or file.
    pub path: PathBuf,
    /// Why.
    #[source]
    pub source: std::io::Error,
}

/// FNV-1a over paths and contents: names the folder, so a new build never reads an old copy.
fn content_hash() -> u64 {
    let mut h = crate::fnv::Fnv::new();
    for (path, bytes) in FILES {
        h.eat(path.bytes().chain([0]).chain(bytes.iter().copied()).chain([0]));
    }
    h.finish()
}

/// The folders semgrasp caches files in, first choice first.
pub fn cache_roots() -> Vec<PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    let mut roots = Vec::new();
    if let Some(d) = var("SEMGRASP_CACHE") {
        roots.push(d);
    }
    if let Some(d) = var("XDG_CACHE_HOME") {
        roots.push(d.join("semgrasp"));
    }
    if let Some(d) = var("HOME") {
        roots.push(d.join(".cache").join("semgrasp"));
    }
    roots.push(std::env::temp_dir().join("semgrasp"));
    roots
}

/// Writes `text` to the cache file `file` through a temporary sibling renamed into place, so a
/// reader sees the whole file or none (its folder made first); whether it was written. A cache
/// that cannot be written is skipped by its callers: the value is rebuilt next time.
pub fn write_cache_file(file: &Path, text: &str) -> bool {
    // A name of its own per writer: threads of one process may write the same file.
    static WRITERS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITERS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = file.with_extension(format!("tmp{}.{n}", std::process::id()));
    let written = file.parent().is_some_and(|d| std::fs::create_dir_all(d).is_ok())
        && std::fs::write(&tmp, text).is_ok()
        && std::fs::rename(&tmp, file).is_ok();
    if !written {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Writes the files under `root/assets-HASH` (through a temporary sibling renamed into place).
fn write_under(root: &Path) -> Result<PathBuf, AssetsError> {
    let hash = content_hash();
    let dir = root.join(format!("assets-{hash:016x}"));
    if dir.is_dir() {
        return Ok(dir);
    }
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| AssetsError { path, source }
    };
    let tmp = root.join(format!(".assets-{hash:016x}.{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(err(&tmp))?;
    for (rel, bytes) in FILES {
        let out = tmp.join(rel);
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent).map_err(err(parent))?;
        }
        std::fs::write(&out, bytes).map_err(err(&out))?;
    }
    match std::fs::rename(&tmp, &dir) {
        Ok(()) => Ok(dir),
        // Another process put the same contents there first.
        Err(_) if dir.is_dir() => {
            let _ = std::fs::remove_dir_all(&tmp);
            Ok(dir)
        }
        Err(source) => {
            let _ = std::fs::remove_dir_all(&tmp);
            Err(AssetsError { path: dir, source })
        }
    }
}

/// The assets folder: `$SEMGRASP_ASSETS` when set, else the embedded files written out once
/// (the first cache folder that takes them).
pub fn dir() -> Result<PathBuf, AssetsError> {
    static DIR: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    if let Some(d) = std::env::var_os("SEMGRASP_ASSETS").filter(|v| !v.is_empty()) {
        return Ok(PathBuf::from(d));
    }
    let found = DIR.get_or_init(|| {
        let mut last = None;
        for root in cache_roots() {
            match write_under(&root) {
                Ok(d) => return Ok(d),
                Err(e) => last = Some(e),
            }
        }
        Err(last.map_or_else(|| "no cache folder".to_string(), |e| e.to_string()))
    });
    found.clone().map_err(|msg| AssetsError {
        path: cache_roots().into_iter().next().unwrap_or_default(),
        source: std::io::Error::other(msg),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_files_are_the_assets_folder() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
        assert!(FILES.iter().any(|(p, _)| *p == "hands/sah/sah_right.json"));
        for (rel, bytes) in FILES {
            assert_eq!(std::fs::read(root.join(rel)).unwrap(), *bytes, "{rel}");
        }
    }

    #[test]
    fn written_out_once_per_content() {
        let root = std::env::temp_dir().join(format!("semgrasp-assets-test-{}", std::process::id()));
        let a = write_under(&root).unwrap();
        let b = write_under(&root).unwrap();
        assert_eq!(a, b);
        for (rel, bytes) in FILES {
            assert_eq!(std::fs::read(a.join(rel)).unwrap(), *bytes, "{rel}");
        }
        std::fs::remove_dir_all(&root).unwrap();
    }
}

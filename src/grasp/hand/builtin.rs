//! The built-in hands: every sidecar under `assets/hands` (the SAH the project authors, and
//! sidecars that point at the shared data's hands), found by name.
//!
//! In: a name (`sah_right`, `svh_left`, ...) or a path (sidecar `.json`, `.urdf`, GraspIt!
//! `.xml`). Out: the loaded [`Hand`]. The assets folder is `$SEMGRASP_ASSETS`, else the
//! crate's own `assets`.

use super::HandError;
use super::model::Hand;
use super::urdf::UrdfOptions;
use std::path::{Path, PathBuf};

/// The assets folder.
pub fn assets_dir() -> PathBuf {
    std::env::var_os("SEMGRASP_ASSETS")
        .map_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"), PathBuf::from)
}

/// Built-in hands as `(name, sidecar path)`, sorted by name.
pub fn builtin() -> Vec<(String, PathBuf)> {
    let mut out = Vec::new();
    let root = assets_dir().join("hands");
    let mut dirs = vec![root];
    while let Some(d) = dirs.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if let Some(stem) = p
                .file_stem()
                .and_then(|s| s.to_str())
                .filter(|_| p.extension().and_then(|x| x.to_str()) == Some("json"))
            {
                out.push((stem.to_string(), p.clone()));
            }
        }
    }
    out.sort();
    out
}

/// Loads a hand by built-in name or path.
pub fn load(name_or_path: &str, opts: &UrdfOptions) -> Result<Hand, HandError> {
    let p = Path::new(name_or_path);
    match p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("json") => super::sidecar::load(p, opts),
        Some("urdf") => super::urdf::load(p, opts),
        Some("xml") => super::graspit::load(p, opts),
        _ => {
            let all = builtin();
            match all.iter().find(|(n, _)| n == name_or_path) {
                Some((_, path)) => super::sidecar::load(path, opts),
                None => Err(HandError::format(
                    p,
                    format!(
                        "no built-in hand of that name (known: {}) and not a .json, .urdf or .xml path",
                        all.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ")
                    ),
                )),
            }
        }
    }
}

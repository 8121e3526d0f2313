//! The hand search path: where hand descriptions that semgrasp does not ship are found.
//!
//! In: folders, in order: those given by the caller (`--hand-path`), then `$SEMGRASP_HANDS`
//! (a `:`-separated list, like `PATH`). Out: the file a sidecar's `search:REL` names, from the
//! first folder that holds it, or an error that says where it looked. The shared test data is
//! never looked at unless it is on the path; a database restores its own hand tree and needs no
//! search.

use super::HandError;
use std::path::{Component, Path, PathBuf};

/// The sidecar prefix of a path found on the search path.
pub const PREFIX: &str = "search:";

/// Folders searched in order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct HandPath {
    /// The folders.
    pub dirs: Vec<PathBuf>,
}

impl HandPath {
    /// The given folders, then those of `$SEMGRASP_HANDS`.
    pub fn with_env(dirs: impl IntoIterator<Item = PathBuf>) -> HandPath {
        let mut all: Vec<PathBuf> = dirs.into_iter().collect();
        if let Some(v) = std::env::var_os("SEMGRASP_HANDS") {
            all.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
        }
        HandPath { dirs: all }
    }

    /// `$SEMGRASP_HANDS` alone.
    pub fn from_env() -> HandPath {
        HandPath::with_env([])
    }

    /// Where `rel` (a relative path without `..`) is found; `sidecar` names the file that asked.
    pub fn find(&self, rel: &str, sidecar: &Path) -> Result<PathBuf, HandError> {
        let p = Path::new(rel);
        if rel.is_empty() || !p.components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir)) {
            return Err(HandError::format(
                sidecar,
                format!(
                    "{PREFIX}{rel}: a search path must be relative and stay inside its folder (no .., no root)"
                ),
            ));
        }
        self.dirs.iter().map(|d| d.join(p)).find(|c| c.exists()).ok_or_else(|| {
            HandError::format(
                sidecar,
                format!("{PREFIX}{rel}: not found on the hand search path ({})", self.describe()),
            )
        })
    }

    /// The folders for people: `a, b (from --hand-path and SEMGRASP_HANDS)`, or how to set one.
    pub fn describe(&self) -> String {
        if self.dirs.is_empty() {
            "empty: set SEMGRASP_HANDS or pass --hand-path".into()
        } else {
            let dirs: Vec<String> = self.dirs.iter().map(|d| d.display().to_string()).collect();
            format!("{}; from --hand-path and SEMGRASP_HANDS", dirs.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_in_order_and_refuses_to_leave_the_folder() {
        let root = std::env::temp_dir().join(format!("semgrasp-search-{}", std::process::id()));
        let (a, b) = (root.join("a"), root.join("b"));
        std::fs::create_dir_all(a.join("h")).unwrap();
        std::fs::create_dir_all(b.join("h")).unwrap();
        std::fs::write(a.join("h/x.urdf"), "").unwrap();
        std::fs::write(b.join("h/x.urdf"), "").unwrap();
        std::fs::write(b.join("h/y.urdf"), "").unwrap();
        let path = HandPath { dirs: vec![a.clone(), b.clone()] };
        let s = Path::new("s.json");
        assert_eq!(path.find("h/x.urdf", s).unwrap(), a.join("h/x.urdf"));
        assert_eq!(path.find("h/y.urdf", s).unwrap(), b.join("h/y.urdf"));
        let e = path.find("h/z.urdf", s).unwrap_err().to_string();
        assert!(e.contains("not found on the hand search path") && e.contains("s.json"), "{e}");
        for bad in ["../a/h/x.urdf", "h/../../etc/hostname", "/etc/hostname", ""] {
            let e = path.find(bad, s).unwrap_err().to_string();
            assert!(e.contains("stay inside its folder"), "{bad}: {e}");
        }
        assert!(HandPath::default().describe().contains("SEMGRASP_HANDS"));
        std::fs::remove_dir_all(&root).unwrap();
    }
}

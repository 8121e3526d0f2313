//! semgrasp-testdata locates the shared real-world data (`../shared/data` beside the workspace,
//! or `$SEMGRASP_DATA`) for tests and benches. The product never uses it: hands are found on
//! the hand search path (`semgrasp_core::grasp::hand::search`), objects by the paths given.
//!
//! In: the environment variable `SEMGRASP_DATA` or the workspace's location. Out: the data folder,
//! or an error that says where it looked. Tests and benches use [`require`], which fails loudly
//! instead of silently skipping when the data is absent.

use std::path::{Path, PathBuf};

/// The data folder could not be found.
#[derive(Debug, thiserror::Error)]
#[error(
    "the shared test data was not found (looked in: {}); set SEMGRASP_DATA to the folder that holds MANIFEST.md",
    .looked.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
)]
pub struct DataNotFound {
    /// Every folder that was tried, in order.
    pub looked: Vec<PathBuf>,
}

/// The shared data folder: `$SEMGRASP_DATA` if set, else `../shared/data` beside the workspace
/// (or beside the current directory).
pub fn shared_data_dir() -> Result<PathBuf, DataNotFound> {
    let mut looked = Vec::new();
    if let Some(dir) = std::env::var_os("SEMGRASP_DATA") {
        let dir = PathBuf::from(dir);
        if dir.join("MANIFEST.md").is_file() {
            return Ok(dir);
        }
        looked.push(dir);
    }
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut candidates = vec![workspace.join("../shared/data")];
    if let Ok(cwd) = std::env::current_dir() {
        candidates.push(cwd.join("../shared/data"));
    }
    for dir in candidates {
        if dir.join("MANIFEST.md").is_file() {
            return Ok(dir);
        }
        looked.push(dir);
    }
    Err(DataNotFound { looked })
}

/// A file inside the shared data folder; panics with a clear message when the data is absent.
/// Meant for tests and benches, which must fail rather than skip without their data.
#[expect(clippy::panic, reason = "tests and benches fail loudly without their data")]
pub fn require(relative: &str) -> PathBuf {
    match shared_data_dir() {
        Ok(dir) => {
            let path = dir.join(relative);
            if !path.exists() {
                panic!("shared data file {} is missing", path.display());
            }
            path
        }
        Err(e) => panic!("{e}"),
    }
}

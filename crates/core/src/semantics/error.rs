//! Errors of mesh import and property computation. Each names the file and, where it applies,
//! the line (text formats) or byte offset (binary formats).

use std::path::PathBuf;

/// Anything that stops a mesh from loading.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file's extension names no format semgrasp reads.
    #[error("{}: unknown mesh format {ext:?}; expected .obj, .ply, .stl, .iv or a GraspIt! object .xml", file.display())]
    UnknownFormat {
        /// The file.
        file: PathBuf,
        /// Its extension.
        ext: String,
    },
    /// A text format is malformed at a line.
    #[error("{}:{line}: {msg}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// A binary format is malformed at a byte offset.
    #[error("{}: at byte {offset}: {msg}", file.display())]
    Binary {
        /// The file.
        file: PathBuf,
        /// Byte offset from the start of the file.
        offset: u64,
        /// What is wrong.
        msg: String,
    },
    /// The mesh parsed but cannot be used (empty, only degenerate triangles, ...).
    #[error("{}: {msg}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// The mesh has no convex hull to compute its properties on.
    #[error("{}: {source}", file.display())]
    Hull {
        /// The file.
        file: PathBuf,
        /// Why the hull failed.
        source: super::hull::HullError,
    },
}

impl MeshError {
    pub(crate) fn parse(file: &std::path::Path, line: usize, msg: impl Into<String>) -> Self {
        Self::Parse { file: file.to_path_buf(), line, msg: msg.into() }
    }
    pub(crate) fn binary(file: &std::path::Path, offset: u64, msg: impl Into<String>) -> Self {
        Self::Binary { file: file.to_path_buf(), offset, msg: msg.into() }
    }
    pub(crate) fn invalid(file: &std::path::Path, msg: impl Into<String>) -> Self {
        Self::Invalid { file: file.to_path_buf(), msg: msg.into() }
    }
}

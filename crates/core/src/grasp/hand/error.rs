//! Errors of hand loading. Each names the file and the element (link, joint, mesh) at fault.

use std::path::PathBuf;

/// Anything that stops a hand from loading.
#[derive(Debug, thiserror::Error)]
pub enum HandError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not a usable description (not XML, not URDF, bad JSON, ...).
    #[error("{}: {msg}", file.display())]
    Format {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// An element refers to something that is not there or contradicts the rest.
    #[error("{}: {element}: {msg}", file.display())]
    Element {
        /// The file.
        file: PathBuf,
        /// The element, e.g. `joint "j1"` or `link "palm"`.
        element: String,
        /// What is wrong.
        msg: String,
    },
    /// A link's mesh failed to load.
    #[error("{}: link {link:?}: {source}", file.display())]
    Mesh {
        /// The hand file.
        file: PathBuf,
        /// The link.
        link: String,
        /// The mesh error (it names the mesh file).
        source: Box<crate::semantics::MeshError>,
    },
    /// A sidecar's description failed to load.
    #[error("{}: with its description: {source}", file.display())]
    Description {
        /// The sidecar.
        file: PathBuf,
        /// Why the description did not load (it names the description file).
        source: Box<HandError>,
    },
    /// The embedded assets could not be written out.
    #[error(transparent)]
    Assets(#[from] super::assets::AssetsError),
}

impl HandError {
    pub(crate) fn element(
        file: &std::path::Path,
        element: impl Into<String>,
        msg: impl Into<String>,
    ) -> Self {
        HandError::Element { file: file.to_path_buf(), element: element.into(), msg: msg.into() }
    }
    pub(crate) fn format(file: &std::path::Path, msg: impl Into<String>) -> Self {
        HandError::Format { file: file.to_path_buf(), msg: msg.into() }
    }
}

//! Errors from reading, validating and writing meshes and segmentations.
//!
//! Every variant names the file and, where there is one, the element at fault (a line, a byte
//! offset, a face or vertex number), because the person reading the message has to find it.

use std::fmt;
use std::path::PathBuf;

/// Where in a file a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Position {
    /// A 1-based line of a text file.
    Line(usize),
    /// A 0-based byte offset into a binary file.
    Byte(u64),
    /// Nowhere more precise than the file (or the element number says it all).
    File,
}

impl Position {
    /// `": line 4"`, `": byte offset 120"`, or nothing for [`Position::File`]: the piece that
    /// follows the file name in messages.
    pub fn suffix(&self) -> String {
        match self {
            Position::File => String::new(),
            other => format!(": {other}"),
        }
    }
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Position::Line(n) => write!(f, "line {n}"),
            Position::Byte(o) => write!(f, "byte offset {o}"),
            Position::File => f.write_str("file"),
        }
    }
}

/// A mesh, a segmentation file or a mesh operation failed; always the input's fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be opened or read (missing, a directory, permissions).
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error. Not a `source`: the message already includes it, and error chains
        /// printed with causes would repeat it.
        error: std::io::Error,
    },
    /// The file's extension names no format nimbus reads.
    #[error("{}: unknown mesh format {ext:?} (expected .ply, .obj, .stl or .off)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// The extension as given (empty when there is none).
        ext: String,
    },
    /// The file does not follow its format.
    #[error("{}{}: {message}", path.display(), at.suffix())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Where the problem is.
        at: Position,
        /// What is wrong, naming the element (e.g. "face 12").
        message: String,
    },
    /// The file ends before all the elements its header announces.
    #[error(
        "{}{}: file is truncated inside {element} (the header announces {expected} {kind})",
        path.display(),
        at.suffix()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Where the data stops (the start of the element that could not be read).
        at: Position,
        /// The element being read, e.g. "face 17".
        element: String,
        /// What kind of element, plural ("vertices", "faces", "facets").
        kind: String,
        /// How many the header announced.
        expected: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error(
        "{}{}: face {face} refers to vertex {index}, but there are only {vertices} vertices",
        path.display(),
        at.suffix()
    )]
    IndexOutOfRange {
        /// The file.
        path: PathBuf,
        /// Where the face is.
        at: Position,
        /// The 0-based face number, in file order.
        face: usize,
        /// The offending index.
        index: i64,
        /// The number of vertices.
        vertices: usize,
    },
    /// A face with fewer than three vertices.
    #[error(
        "{}{}: face {face} has {count} vertices; a face needs at least 3",
        path.display(),
        at.suffix()
    )]
    ShortFace {
        /// The file.
        path: PathBuf,
        /// Where the face is.
        at: Position,
        /// The 0-based face number, in file order.
        face: usize,
        /// How many vertices it lists.
        count: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error(
        "{}{}: vertex {vertex} has a non-finite coordinate {value}",
        path.display(),
        at.suffix()
    )]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// Where the vertex is.
        at: Position,
        /// The 0-based vertex number.
        vertex: usize,
        /// The bad value.
        value: f64,
    },
    /// The mesh has no faces (or no vertices).
    #[error("{}: the mesh is empty ({what})", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
        /// What is missing.
        what: String,
    },
    /// A segmentation does not have one label per face.
    #[error("{}: has {found} labels but the mesh has {expected} faces", path.display())]
    LabelCount {
        /// The segmentation file.
        path: PathBuf,
        /// The mesh's face count.
        expected: usize,
        /// The number of labels in the file.
        found: usize,
    },
    /// A value given to a mesh operation is out of its range (e.g. a highlighted segment that
    /// does not exist).
    #[error("{0}")]
    Invalid(String),
}

impl MeshError {
    /// Shorthand for [`MeshError::Malformed`].
    pub(crate) fn malformed(
        path: &std::path::Path,
        at: Position,
        message: impl Into<String>,
    ) -> Self {
        MeshError::Malformed {
            path: path.to_path_buf(),
            at,
            message: message.into(),
        }
    }

    /// Shorthand for [`MeshError::Truncated`] while reading element `index` of a kind whose
    /// plural is `kind`.
    pub(crate) fn truncated(
        path: &std::path::Path,
        at: Position,
        element: String,
        kind: &str,
        expected: usize,
    ) -> Self {
        MeshError::Truncated {
            path: path.to_path_buf(),
            at,
            element,
            kind: kind.to_string(),
            expected,
        }
    }

    /// Shorthand for [`MeshError::Io`].
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        MeshError::Io {
            path: path.to_path_buf(),
            error: source,
        }
    }
}

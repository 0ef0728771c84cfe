//! The crate's top-level error type and the exit code each kind of failure maps to.

use std::path::PathBuf;

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in nimbus, grouped by whose fault it is.
///
/// [`Error::exit_code`] gives 2 for bad input (a scene, a mesh, a flag, an environment the user can
/// fix) and 1 for internal failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene file failed to parse or validate; the payload carries the span for diagnostics.
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    /// The geometry cannot be rendered (bad parameter, divergent IFS).
    #[error(transparent)]
    Geom(#[from] crate::geom::GeomError),
    /// A mesh or segmentation file is unreadable or invalid.
    #[error(transparent)]
    Mesh(#[from] crate::mesh::MeshError),
    /// Segmentation parameters the mesh cannot satisfy (k out of range, bad threshold).
    #[error(transparent)]
    Segment(#[from] crate::segment::SegmentError),
    /// A requested resource exceeds a configured budget.
    #[error("{what} needs about {estimate}, over the limit of {limit}; raise it with {flag}")]
    Budget {
        /// What would be allocated or written.
        what: String,
        /// Human-readable estimate.
        estimate: String,
        /// Human-readable limit.
        limit: String,
        /// The command-line flag that raises the limit.
        flag: String,
    },
    /// Invalid arguments or options that do not come from a file.
    #[error("{0}")]
    Usage(String),
    /// An input file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// An output could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
        /// Whether the user can fix it (missing or unwritable directory) rather than a failure
        /// in the middle of a write.
        user_fixable: bool,
    },
    /// Image or GIF encoding failed.
    #[error("encoding {} failed: {message}", path.display())]
    Encode {
        /// The output file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// The operation was cancelled (Ctrl-C or a newer watch event).
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// The process exit code for this error: 2 for bad input, 130 for an interrupt, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Scene(_) | Error::Geom(_) | Error::Budget { .. } | Error::Usage(_) => 2,
            Error::Read { .. } => 2,
            Error::Mesh(_) => 2,
            Error::Segment(_) => 2,
            Error::Write { user_fixable, .. } => {
                if *user_fixable {
                    2
                } else {
                    1
                }
            }
            Error::Encode { .. } => 1,
            Error::Interrupted => crate::interrupt::exit_code(),
        }
    }
}

//! The crate's top-level error type and the exit code each kind of failure maps to.

use std::path::PathBuf;

pub use nimbus_base::{Budget, Setting};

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
    /// A mesh that was read cannot be measured: no face has area, or the one measure a map
    /// shows fails on it.
    #[error("{}: {source}", mesh.display())]
    Measure {
        /// The mesh, as the row or the job names it.
        mesh: PathBuf,
        /// Why.
        source: crate::measure::MeasureError,
    },
    /// A requested resource exceeds a configured budget.
    #[error("{what} needs about {estimate}, over the {budget} budget of {limit}")]
    Budget {
        /// What would be allocated or written.
        what: String,
        /// Human-readable estimate.
        estimate: String,
        /// Human-readable limit.
        limit: String,
        /// Which budget (the command line names the flag that raises it).
        budget: Budget,
    },
    /// A run option (a command-line flag, or a caller's setting) has an unusable value. The
    /// message follows the option's name; the command line puts its flag there.
    #[error("{option} {message}")]
    Option {
        /// The option.
        option: Setting,
        /// What is wrong with its value.
        message: String,
    },
    /// Invalid arguments or options that do not come from a file.
    #[error("{0}")]
    Usage(String),
    /// A failure that is not the input's fault: a bug, a panicked thread, the system refusing
    /// threads or a file watcher.
    #[error("internal error: {0}")]
    Internal(String),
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
    /// Some meshes of a batch could not be read or measured (each is reported in its row).
    #[error("{failed} of {total} meshes could not be measured")]
    BatchFailed {
        /// How many failed.
        failed: usize,
        /// How many there were.
        total: usize,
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
            Error::Option { .. } => 2,
            Error::Internal(_) => 1,
            Error::Read { .. } => 2,
            Error::Mesh(_) => 2,
            Error::Segment(_) => 2,
            Error::Measure { .. } => 2,
            Error::BatchFailed { .. } => 2,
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

/// A lower layer's failure as the same failure of the whole program (same message, same exit
/// code).
impl From<nimbus_base::Error> for Error {
    fn from(e: nimbus_base::Error) -> Self {
        use nimbus_base::Error as Base;
        match e {
            Base::Budget {
                what,
                estimate,
                limit,
                budget,
            } => Error::Budget {
                what,
                estimate,
                limit,
                budget,
            },
            Base::Option { option, message } => Error::Option { option, message },
            Base::Usage(m) => Error::Usage(m),
            Base::Internal(m) => Error::Internal(m),
            Base::Read { path, source } => Error::Read { path, source },
            Base::Write {
                path,
                source,
                user_fixable,
            } => Error::Write {
                path,
                source,
                user_fixable,
            },
            Base::Encode { path, message } => Error::Encode { path, message },
            Base::Interrupted => Error::Interrupted,
            // `nimbus_base::Error` is non-exhaustive for other crates; a new kind of failure
            // added there without a mapping here is a bug, reported as such.
            other => Error::Internal(other.to_string()),
        }
    }
}

/// A scene that cannot be loaded, as the program's error (same message, same exit code).
impl From<crate::scene::LoadError> for Error {
    fn from(e: crate::scene::LoadError) -> Self {
        match e {
            crate::scene::LoadError::Base(e) => e.into(),
            crate::scene::LoadError::Scene(e) => Error::Scene(e),
            other => Error::Internal(other.to_string()),
        }
    }
}

//! The crate's top-level error type and the exit code each kind of failure maps to.

pub use nimbus_base::error::compact_numbers;
use std::path::PathBuf;

/// The failures every layer shares, under the name the program's code uses for them.
pub use nimbus_base::Error as Failure;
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
    /// A failure every layer can meet (a budget, an option, a file, an encoder, an interrupt,
    /// a bug), with its own message and exit code.
    #[error(transparent)]
    Base(#[from] Failure),
    /// Some meshes of a batch could not be read or measured (each is reported in its row).
    #[error("{failed} of {total} meshes could not be measured")]
    BatchFailed {
        /// How many failed.
        failed: usize,
        /// How many there were.
        total: usize,
    },
}

impl Error {
    /// The process exit code for this error: 2 for bad input, 130 or 143 after an interrupt, 1
    /// for internal failures (see [`Failure::exit_code`]).
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Scene(_) | Error::Geom(_) | Error::Mesh(_) | Error::Segment(_) => 2,
            Error::Measure { .. } | Error::BatchFailed { .. } => 2,
            Error::Base(failure) => failure.exit_code(),
        }
    }
}

/// A scene that cannot be loaded, as the program's error (same message, same exit code).
impl From<crate::scene::LoadError> for Error {
    fn from(e: crate::scene::LoadError) -> Self {
        match e {
            crate::scene::LoadError::Base(e) => Error::Base(e),
            crate::scene::LoadError::Scene(e) => Error::Scene(e),
            other => Error::Base(Failure::Internal(other.to_string())),
        }
    }
}

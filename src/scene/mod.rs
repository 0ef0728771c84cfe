//! Scene files: parsing, validation and diagnostics.

use thiserror::Error;

/// A scene file that failed to parse or validate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SceneError {
    /// Placeholder until the scene module lands.
    #[error("{0}")]
    Invalid(String),
}

//! Geometry: quadratic Bézier curves, the affine maps of the QBCIFS theorem, pooled IFSs.

use thiserror::Error;

/// Why a curve or an IFS cannot be rendered.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GeomError {
    /// Placeholder until the QBCIFS module lands.
    #[error("{0}")]
    Invalid(String),
}

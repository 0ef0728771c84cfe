//! Why a measure cannot be computed, or its parameters cannot be used.
//!
//! The texts are what users read: the CLI prints them, a failed measure carries one in its
//! JSON (`{"error": "..."}`) and CSV cells, and scene diagnostics quote them. Several echo the
//! point where molaR itself stops, so they are worded as molaR's failure, not nimbus's.

use super::Fixes;
use super::alpha_hull::HullError;
use crate::mesh::MeshError;

/// A measure that cannot be computed on a mesh, or a parameter out of its range; always the
/// input's fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeasureError {
    /// A fix name that is none of [`Fixes::NAMES`].
    #[error("{name:?}: expected {}", Fixes::NAMES.join(", "))]
    UnknownFix {
        /// The name as given.
        name: String,
    },
    /// A parameter that is NaN or infinite.
    #[error("{name} must be a finite number, not {value}")]
    NotFinite {
        /// The parameter, named as on the command line.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A finite parameter outside its range.
    #[error("{name} {expected}, not {value}")]
    OutOfRange {
        /// The parameter, named as on the command line.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, phrased to follow the parameter's name.
        expected: &'static str,
    },
    /// A count below its minimum.
    #[error("{name} must be at least {min}")]
    TooFew {
        /// The parameter, named as on the command line.
        name: &'static str,
        /// The smallest accepted count.
        min: u32,
    },
    /// Cleaning would leave no face.
    #[error("all {faces} faces have zero area")]
    ZeroArea {
        /// The mesh's face count.
        faces: usize,
    },
    /// The cleaned mesh could not be built.
    #[error("{0}")]
    Mesh(#[from] MeshError),
    /// DNE's split outlier scope needs a quantile in each group, and one group is empty.
    #[error("the split outlier scope needs both convex and concave faces")]
    SplitScopeOneSided,
    /// OPC: every normal is vertical or degenerate, so no face falls in a bin.
    #[error("no face has a defined xy-direction")]
    NoDirection,
    /// RFI needs a boundary to take a footprint.
    #[error("the footprint of a closed surface is undefined")]
    ClosedSurface,
    /// RFI: a fan triangle of the footprint has no area; R's inside test meets a NaN there.
    #[error("missing value where TRUE/FALSE needed (a degenerate fan triangle)")]
    DegenerateFan,
    /// Slope is an area-weighted mean, undefined without area.
    #[error("the surface has no area")]
    NoArea,
    /// RFI: the α-hull of the footprint could not be built.
    #[error("{0}")]
    Hull(#[from] HullError),
}

impl MeasureError {
    /// The parameter a [`super::Params::validate`] error names, spelled as on the command line
    /// (`min-area`); `None` for errors about the mesh rather than a parameter.
    pub fn parameter(&self) -> Option<&'static str> {
        match self {
            MeasureError::NotFinite { name, .. }
            | MeasureError::OutOfRange { name, .. }
            | MeasureError::TooFew { name, .. } => Some(name),
            _ => None,
        }
    }
}

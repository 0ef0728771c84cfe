//! Geometry: quadratic Bézier curves, the affine maps of the QBCIFS theorem, space curves, and
//! pooled IFSs of either space ([`Space`]).

pub(crate) mod bezier;
pub mod camera;
mod colour;
mod ifs;
mod qbcifs;
pub mod space;
mod spaces;

pub use bezier::{DeCasteljau, QuadBezier};
pub use colour::{ColourMap, Linear, colour_settle_steps, joint_linear_part};
pub use ifs::{CurveSpec, DIVERGENCE_THRESHOLD, Ifs, LeastSquaresFit, is_uniform};
pub use qbcifs::{CurveMaps, MapKind, qbcifs_maps};
pub use spaces::{Plane, Space, Space3, SplitCurve, SplitMaps, fixed_point, operator_norm};

use thiserror::Error;

/// Why a curve or an IFS cannot be rendered.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GeomError {
    /// The split parameter is outside the open interval (0, 1).
    #[error("the split parameter u must lie strictly between 0 and 1, got {u}")]
    InvalidSplit {
        /// The offending value.
        u: f64,
    },
    /// A coordinate is NaN or infinite.
    #[error("non-finite coordinates in {what}")]
    NonFinite {
        /// What held them.
        what: String,
    },
    /// An IFS needs at least one curve.
    #[error("no curves: a cloud needs at least one curve")]
    NoCurves,
    /// A curve weight is not a positive finite number.
    #[error("curve '{curve}': weight must be positive and finite, got {weight}")]
    InvalidWeight {
        /// The curve.
        curve: String,
        /// The weight.
        weight: f64,
    },
    /// A curve's colour is outside [0, 1] or its blend outside (0, 1].
    #[error("curve '{curve}': colours must lie in [0, 1] and the blend in (0, 1]")]
    InvalidColour {
        /// The curve.
        curve: String,
    },
    /// A curve's maps could not be built.
    #[error("curve '{curve}': {source}")]
    Curve {
        /// The curve.
        curve: String,
        /// Why.
        source: Box<GeomError>,
    },
    /// The pooled IFS does not contract on average, so the chaos game would diverge.
    #[error(
        "the pooled IFS diverges (top Lyapunov exponent {exponent:+.3} per step, needs to be \
         below {threshold}); the maps with the largest norms are {}; move those curves' middle \
         control points towards their chords or change their u",
        culprits.iter().map(Culprit::to_string).collect::<Vec<_>>().join(", "),
        threshold = DIVERGENCE_THRESHOLD
    )]
    Divergent {
        /// The estimated exponent.
        exponent: f64,
        /// The maps with the largest norms, largest first.
        culprits: Vec<Culprit>,
    },
    /// An error at one frame of an animation.
    #[error("at t = {time} s (frame {frame}): {source}")]
    AtFrame {
        /// Frame index, 0-based.
        frame: usize,
        /// Time in seconds.
        time: f64,
        /// Why.
        source: Box<GeomError>,
    },
}

/// One map a divergence blames: the curve it comes from, by index in pool order (so a caller
/// can locate the curve without reading its name back out of a message) and by name.
#[derive(Debug, Clone, PartialEq)]
pub struct Culprit {
    /// The curve's index in pool order.
    pub curve: usize,
    /// The curve's name.
    pub name: String,
    /// Which of the curve's two maps: 1 for w1, 2 for w2.
    pub map: u8,
    /// The map's operator norm.
    pub norm: f64,
}

impl std::fmt::Display for Culprit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "w{} of '{}' (norm {:.3})",
            self.map, self.name, self.norm
        )
    }
}

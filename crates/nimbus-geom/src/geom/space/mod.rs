//! Space curves as IFS attractors: cubic Bézier curves in R³ with their exact affine maps, the
//! planar rule for quadratics (issue 17). They pool into the same [`crate::geom::Ifs`] as the
//! plane's curves, as an `Ifs<Space3>`.

mod cubic;
mod curve;
mod fit;
mod planar;
mod sym3;

pub use cubic::{
    COPLANAR_CONDITION, NEAR_FLAT_CONDITION, SpaceFit, SpaceMapKind, SpaceMaps, cubic_maps,
};
pub use curve::SpaceCurve;
pub use fit::fit_affine3;
pub use planar::{planar_maps, plane_frame};
pub use sym3::{condition_number, operator_norm3};

/// One space curve's contribution to a pooled IFS.
pub type SpaceCurveSpec = crate::geom::CurveSpec<SpaceCurve>;

//! Space curves as IFS attractors: cubic Bézier curves in R³ with their exact affine maps, the
//! planar rule for quadratics, and the pooled 3-D IFS (issue 17).

mod cubic;
mod curve;
mod fit;
mod ifs3;
mod planar;
mod sym3;

pub use cubic::{COPLANAR_CONDITION, NEAR_FLAT_CONDITION, SpaceMapKind, SpaceMaps, cubic_maps};
pub use curve::SpaceCurve;
pub use fit::fit_affine3;
pub use ifs3::{Ifs3, SpaceCurveSpec, SpaceFit, fixed_point3};
pub use planar::{planar_maps, plane_frame};
pub use sym3::{condition_number, operator_norm3};

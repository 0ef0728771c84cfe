//! Principal curvatures of a mesh's vertices: a property of the surface, used by the watershed
//! segmentation and by surface measures.
//!
//! - `tensor`: Rusinkiewicz's per-face tensor over the 1-ring ([`principal_curvatures`]);
//! - `fit`: a quadric fitted over k rings, a larger-scale estimate ([`quadric_curvatures`]).

mod fit;
mod tensor;

pub use fit::quadric_curvatures;
pub use tensor::{Curvature, corner_areas, max_weighted_normals, principal_curvatures};

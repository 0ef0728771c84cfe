//! nimbus's maths (L1): [`timeline`] (keyframes and easing) and [`geom`] (quadratic Bézier
//! curves, the QBCIFS maps, space curves, pooled IFSs of the plane and of space and their
//! convergence check). Depends only on `nimbus-base`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod geom;
pub mod timeline;

//! nimbus's meshes (L1) and the algorithms on them (L2): [`mesh`] (triangle meshes: reading,
//! writing, topology, curvature), [`segment`] (the paper's four segmentation algorithms and the
//! Princeton benchmark's metrics) and [`measure`] (molaR's dental topography). `segment` and
//! `measure` are siblings that never import each other. Depends only on `nimbus-base`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod measure;
pub mod mesh;
pub mod segment;

//! nimbus's renderers (L2): [`render`] (the chaos game into density histograms for any space
//! and target, tone mapping, figure layout, the mesh rasterizer). Depends on `nimbus-base`,
//! `nimbus-geom` and `nimbus-mesh`; never on the encoders, the scene or the pipeline.
// Denied, not forbidden: the SIMD walkers of `render/lanes.rs` call into SSE2 functions, the
// crate's one `unsafe` (see there why it is sound).
#![deny(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod render;

//! nimbus's document (L4): [`scene`] (scene files in RON/TOML, parsed and validated with
//! diagnostics, segmentation and measurement jobs included). Depends on `nimbus-base`,
//! `nimbus-geom` and `nimbus-mesh`; never on the renderer or the pipeline.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod scene;

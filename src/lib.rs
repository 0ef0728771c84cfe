//! nimbus: self-affine clouds from quadratic Bézier curves, and mesh segmentation.
//!
//! # Overview
//!
//! The crate is laid out as a pipeline, one module per stage:
//!
//! - [`scene`]: scene files (RON/TOML), parsed and validated with diagnostics;
//! - [`geom`]: quadratic Bézier curves, the QBCIFS maps, pooled IFSs and their convergence check;
//! - [`render`]: the chaos game into a density histogram, tone mapping, figure layout;
//! - [`output`]: PNG/GIF encoding, frame naming and atomic writes;
//! - [`segment`]: the paper's four mesh segmentation algorithms, the Princeton benchmark's
//!   metrics and segmentation jobs (on the meshes of [`mesh`]).
//!
//! The binary (`src/main.rs`) is a thin command-line front over these modules.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod error;
pub mod geom;
pub mod measure;
pub mod mesh;
pub mod output;
pub mod render;
pub mod scene;
pub mod segment;

pub use error::{Error, Result};
pub mod pipeline;
pub mod timeline;
pub mod watch;

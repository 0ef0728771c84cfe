//! nimbus: self-affine clouds from quadratic Bézier curves, and mesh segmentation.
//!
//! # Overview
//!
//! Data flows `scene -> timeline -> geom -> render -> output` and `mesh -> segment ->
//! render/output`; only [`pipeline`] wires one stage's result into the next. The modules, by
//! layer, lowest first (a module imports only modules of lower layers; `tests/layering.rs`
//! checks it):
//!
//! - L0 leaves: [`error`] (the crate's error type, the one hub that aggregates the stages'
//!   errors), [`files`] (atomic writes, output directories, the bounded input reader),
//!   [`interrupt`] (signals), [`names`] (choices written by name, with "did you mean"), [`rng`]
//!   (the seeded random
//!   streams), [`style`] (colours, layout, tone map), [`pixmap`] (the 8-bit image type);
//! - L1 maths and data: [`timeline`] (keyframes and easing), [`geom`] (quadratic Bézier
//!   curves, the QBCIFS maps, pooled IFSs and their convergence check), [`mesh`] (triangle
//!   meshes: reading, writing, topology, curvature);
//! - L2 algorithms, siblings that never import each other: [`render`] (the chaos game into a
//!   density histogram, tone mapping, figure layout, the mesh rasterizer), [`segment`] (the
//!   paper's four mesh segmentation algorithms and the Princeton benchmark's metrics);
//! - L3 encoders: [`output`] (PNG and GIF encoding, frame naming, the resume manifest);
//! - L4 the document: [`scene`] (scene files in RON/TOML, parsed and validated with
//!   diagnostics, segmentation jobs included);
//! - L5 wiring: [`pipeline`] (a scene's frames, animations, storyboards, render farms,
//!   `check`'s summary, segmentation jobs, turntables);
//! - L6 live: [`watch`] (re-render on every save; `watch --serve`'s preview page).
//!
//! The binary (`src/main.rs`, `src/cli/`) is a thin command-line front over these modules.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod error;

pub use nimbus_base::{files, interrupt, names, pixmap, rng, style};
pub use nimbus_geom::{geom, timeline};
pub use nimbus_mesh::{measure, mesh, segment};
pub use nimbus_output::output;
pub use nimbus_render::render;
pub use nimbus_scene::scene;

pub mod pipeline;

pub mod watch;

pub use error::{Budget, Error, Failure, Result, Setting};

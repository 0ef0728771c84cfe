//! nimbus: self-affine clouds from quadratic Bézier curves, and mesh segmentation.
//!
//! # Overview
//!
//! Data flows `scene -> timeline -> geom -> render -> output` and `mesh -> segment ->
//! render/output`; only [`pipeline`] wires one stage's result into the next. Each layer group is
//! a crate of the workspace, lowest first, and a crate depends only on lower ones (Cargo refuses
//! the rest; `tests/layering.rs` checks the manifests and the modules inside each crate):
//!
//! - `nimbus-base`, the leaves: [`files`], [`interrupt`], [`names`], [`rng`], [`style`],
//!   [`pixmap`] and the failures every layer shares ([`Failure`]);
//! - `nimbus-geom`: [`timeline`] and [`geom`] (curves, the QBCIFS maps, pooled IFSs of the plane
//!   and of space behind one `geom::Space` trait);
//! - `nimbus-mesh`: [`mesh`], and the algorithms on meshes, [`segment`] and [`measure`];
//! - `nimbus-render`: [`render`] (one chaos-game kernel for every space and target, tone
//!   mapping, layout, the mesh rasterizer); `nimbus-output`: [`output`] (the encoders);
//! - `nimbus-scene`: [`scene`] (the scene document: text, hash, spans, validated content);
//! - this crate: [`error`] (the program's error, gathering every stage's), [`pipeline`] (frames,
//!   animations, storyboards, farms, `check`, jobs, turntables) and [`watch`].
//!
//! The modules keep their names here, re-exported from their crates. The binary (`src/main.rs`,
//! `src/cli/`) is a thin command-line front over them.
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

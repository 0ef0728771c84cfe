//! nimbus's leaves, the lowest layer (L0): [`error`] (the failures every layer can meet),
//! [`files`] (atomic writes, output directories, the bounded input reader), [`interrupt`]
//! (signals), [`names`] (choices written by name, with "did you mean"), [`rng`] (the seeded
//! random streams), [`style`] (colours, layout, tone map), [`pixmap`] (the 8-bit image type).
//! This crate depends on no other nimbus crate.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod error;
pub mod files;
pub mod interrupt;
pub mod names;
pub mod pixmap;
pub mod rng;
pub mod style;

pub use error::{Budget, Error, Result, Setting};

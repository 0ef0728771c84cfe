//! The single integration-test binary: one link step on a 2-core CI machine.

mod bad_input;
mod cloud_core;
mod mesh;
mod render;
mod segment;
mod util;

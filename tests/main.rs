//! The single integration-test binary: one link step on a 2-core CI machine.

mod animation;
mod bad_input;
mod cloud_core;
mod errors;
mod farm;
mod layering;
mod mesh;
mod render;
mod robustness;
mod segment;
mod space;
mod util;
mod watch;

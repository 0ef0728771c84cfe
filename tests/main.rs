//! The single integration-test binary: one link step on a 2-core CI machine.

mod animation;
mod bad_input;
mod cloud_core;
mod colour;
mod errors;
mod farm;
mod layering;
mod measure;
mod mesh;
mod reliability;
mod render;
mod robustness;
mod segment;
mod serve;
mod util;
mod watch;

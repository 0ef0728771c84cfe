//! The single integration-test binary: one link step on a 2-core CI machine.

mod animation;
mod bad_input;
mod cloud_core;
mod colour;
mod conventions;
mod document;
mod errors;
mod eval_dataset;
mod farm;
mod layering;
mod light;
mod measure;
mod mesh;
mod mesh_flags;
mod reliability;
mod render;
mod robustness;
mod scatter;
mod segment;
mod serve;
mod space;
mod util;
mod vdb;
mod video;
mod watch;
mod wind;

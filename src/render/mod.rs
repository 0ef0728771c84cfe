//! Rendering: the chaos game into density histograms, tone mapping, figure layout.

mod chaos;
mod chaos_colour;
mod composite;
mod density;
mod frame;
mod image;
mod layout;
mod rng;
mod tonemap;
mod view;

pub use chaos::{
    CHUNK_POINTS, ChaosJob, Histogram, LANES, NoProgress, PackedMap, Progress, histogram_bytes,
    run_chaos, thread_pool,
};
pub use composite::{Look, composite, mono_palette};
pub use density::{Density, DensityFilter, density_filter};
pub use frame::{
    DEFAULT_MAX_MEMORY, FrameSettings, FrameStats, chaos_pass, check_memory, compose, human_bytes,
    render_frame, warmup_for,
};
pub use image::{Image, Indexed, Rgb, Samples, linear_to_srgb, ramp, srgb_to_linear};
pub use layout::{Canvas, Layout, cloud_panel, curves_panel};
pub use rng::{WyRand, mix};
pub use tonemap::{Layer, ToneMap, tone_map, tone_map_density, white_point};
pub use view::ViewWindow;

pub mod mesh;

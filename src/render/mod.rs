//! Rendering: the chaos game into density histograms, tone mapping, figure layout.

mod camera_rig;
mod cells;
mod chaos;
mod chaos3;
mod chaos_colour;
mod colour_sums;
mod composite;
mod density;
mod frame;
mod frame3;
mod layout;
mod tonemap;
mod view;

pub use camera_rig::{CameraRig, FOG_OFF};
pub use chaos::{
    CHUNK_POINTS, ChaosJob, Histogram, LANES, NoProgress, PackedMap, Progress, histogram_bytes,
    run_chaos, thread_pool,
};
pub use chaos3::{ChaosJob3, Fog, PackedMap3, run_chaos3};
pub use colour_sums::ColourSums;
pub use composite::{Look, composite, mono_palette};
pub use density::{Density, density_filter};
pub use frame::{
    DEFAULT_MAX_MEMORY, FrameSettings, FrameStats, Sketch, chaos_pass, check_memory, compose,
    histogram_memory, human_bytes, render_frame, warmup_for, warmup_steps,
};
pub use frame3::{chaos_pass3, space_panel_curves};
pub use layout::{Canvas, PanelCurve, cloud_panel, curves_panel, draw_panel, plane_panel_curves};
pub use tonemap::{Layer, tone_map, tone_map_density, tone_map_histogram, white_point};
pub use view::ViewWindow;

pub mod chart;
pub mod mesh;

//! Rendering: the chaos game (one kernel for the plane and space, into any [`Target`]) into
//! density histograms, tone mapping, figure layout.

mod binned;
mod camera_rig;
mod cells;
mod chaos;
mod colour_sums;
mod composite;
mod density;
mod frame;
mod lanes;
mod layout;
pub mod light;
mod select;
mod target;
mod tonemap;
mod view;
mod walk;

pub use camera_rig::{CameraRig, CameraState};
pub use chaos::{
    CHUNK_POINTS, ChaosJob, ChunkShare, Histogram, LANES, NoProgress, PointBatches, Progress,
    histogram_bytes, run_chaos, run_chaos_share, run_points, thread_pool,
};
pub use colour_sums::ColourSums;
pub use composite::{Look, composite, mono_palette};
pub use density::{Density, density_filter, density_memory};
pub use frame::{
    DEFAULT_MAX_MEMORY, FrameSettings, FrameStats, Sketch, camera_pass, chaos_pass, check_memory,
    compose, compose_lit, filter_memory, histogram_memory, human_bytes, render_frame, walk_warmup,
    warmup_for, warmup_steps,
};
pub use layout::{
    Canvas, PanelCurve, cloud_panel, curves_panel, draw_panel, plane_panel_curves,
    space_panel_curves,
};
pub use target::{CameraView, Fog, Locate, PixelView, PointList, Sink, Target, Visit};
pub use tonemap::{Layer, tone_map, tone_map_density, tone_map_histogram, white_point};
pub use view::ViewWindow;
pub use walk::{PackedMap, PackedMap3, Walk};

pub mod analyse;
pub mod chart;
pub mod mesh;

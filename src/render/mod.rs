//! Rendering: the chaos game into density histograms, tone mapping, figure layout.

mod chaos;
mod rng;
mod view;

pub use chaos::{
    CHUNK_POINTS, ChaosJob, Histogram, LANES, NoProgress, PackedMap, Progress, histogram_bytes,
    run_chaos,
};
pub use rng::{WyRand, mix};
pub use view::ViewWindow;

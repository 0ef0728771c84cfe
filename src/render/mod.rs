//! Rendering: the chaos game into density histograms, tone mapping, figure layout.

pub mod mesh;

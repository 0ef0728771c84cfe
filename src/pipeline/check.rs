//! What `nimbus check` reports: a scene's size and cost, after checking every frame's IFS.

use serde::Serialize;

use super::frames::frame_ifs;
use crate::Result;
use crate::render::human_bytes;
use crate::scene::Scene;

/// A validated scene's vital numbers.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// The scene file.
    pub path: String,
    /// Number of frames.
    pub frames: usize,
    /// Duration in seconds.
    pub duration: f64,
    /// Frames per second.
    pub fps: f64,
    /// Number of curves.
    pub curves: usize,
    /// Affine maps per frame (two per curve).
    pub maps: usize,
    /// Per curve: name, keyframe count, weight.
    pub curve_details: Vec<CurveSummary>,
    /// Output size in pixels.
    pub size: [u32; 2],
    /// Supersampling factor.
    pub supersample: u32,
    /// Chaos-game points per frame.
    pub points_per_frame: u64,
    /// Points over the whole animation (the work estimate).
    pub total_points: u64,
    /// Histogram memory per frame at the machine's thread count.
    pub histogram_memory: String,
    /// Warnings collected over every frame (clamped u, least-squares maps).
    pub warnings: Vec<String>,
}

/// One curve in a [`Summary`].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CurveSummary {
    /// Name.
    pub name: String,
    /// Keyframes (after resolving copies).
    pub keyframes: usize,
    /// Relative weight.
    pub weight: f64,
}

/// Checks every frame's pooled IFS (building and convergence) and summarises the scene.
///
/// # Errors
/// The first frame whose IFS cannot be built or diverges, naming its time and curves.
pub fn summarize(scene: &Scene) -> Result<Summary> {
    let mut warnings: Vec<String> = Vec::new();
    for i in 0..scene.frame_count() {
        let w = if scene.camera.is_some() {
            super::space::frame_ifs3(scene, i)?.2
        } else {
            frame_ifs(scene, i)?.2
        };
        for w in w {
            if !warnings.contains(&w) {
                warnings.push(w);
            }
        }
    }
    let frames = scene.frame_count();
    let c = &scene.canvas;
    let ss = u64::from(c.supersample);
    let threads = super::default_threads() as u64;
    let px = u64::from(c.width) * u64::from(c.height) * ss * ss;
    Ok(Summary {
        path: scene.path.display().to_string(),
        frames,
        duration: scene.duration,
        fps: scene.fps,
        curves: scene.curves.len(),
        maps: 2 * scene.curves.len(),
        curve_details: scene
            .curves
            .iter()
            .map(|c| CurveSummary {
                name: c.name.clone(),
                keyframes: c.track.times().len(),
                weight: c.weight,
            })
            .collect(),
        size: [c.width, c.height],
        supersample: c.supersample,
        points_per_frame: scene.render.points,
        total_points: scene.render.points.saturating_mul(frames as u64),
        histogram_memory: human_bytes(px * 4 * (threads + 1)),
        warnings,
    })
}

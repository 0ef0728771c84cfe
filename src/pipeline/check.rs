//! What `nimbus check` reports: a scene's size and cost, after checking every frame's IFS.

use serde::Serialize;

use super::frames::frame_ifs;
use super::warnings::{WarningEntry, WarningLog};
use crate::Result;
use crate::geom::QuadBezier;
use crate::geom::space::SpaceCurve;
use crate::render::{FrameSettings, check_memory, filter_memory, histogram_memory};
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
    /// Histogram memory per frame at the machine's thread count, in bytes (0 without curves).
    pub histogram_memory: u64,
    /// The density filter's memory per frame on top of the histograms, in bytes (0 without
    /// one).
    pub filter_memory: u64,
    /// The chaos game's time for every frame at this machine's thread count, in seconds: an
    /// estimate from [`chaos_rate`] (the tone map, density filter and encoding not counted).
    pub estimated_seconds: f64,
    /// The rate per thread the estimate assumes ([`chaos_rate`]).
    pub points_per_second: f64,
    /// The threads the estimate assumes (this machine's).
    pub threads: usize,
    /// A lit scene's volume.
    pub light: Option<LightSummary>,
    /// Warnings over every frame (clamped u, least-squares maps), one per kind and curve with
    /// the time range it covers.
    pub warnings: Vec<WarningEntry>,
    /// The segmentation jobs.
    pub jobs: Vec<JobSummary>,
}

/// A lit scene's volume in a [`Summary`].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LightSummary {
    /// Voxels along the volume's longest side.
    pub volume: usize,
    /// Voxels in all (a 2-D scene's slab at its thickest).
    pub voxels: usize,
    /// Scattering octaves.
    pub octaves: u32,
}

/// One segmentation job in a [`Summary`].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct JobSummary {
    /// The tag naming its outputs.
    pub tag: String,
    /// The mesh it segments.
    pub mesh: String,
    /// The method.
    pub method: String,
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

impl Summary {
    /// What `nimbus check --json` prints for a valid scene (and the preview server's
    /// `/scene.json`): the summary with `"ok": true`.
    pub fn to_check_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or_default();
        if let Some(obj) = v.as_object_mut() {
            obj.insert("ok".into(), true.into());
        }
        v
    }
}

/// Chaos-game points per second per thread that `nimbus check` assumes for its time estimate:
/// below the whole-render figures of `cargo bench --bench process` and the kernel's of
/// `cargo bench --bench chaos` on the 2-core development machine (docs/performance.md: 290-320 M
/// points/s per thread into a 1024x1024 histogram, about 130-150 M into 4096x4096), times 0.5
/// for colour sums (0.48-0.57 of grey) and 0.6 for a 3-D camera (0.61-0.69), each once.
pub fn chaos_rate(s: &FrameSettings) -> f64 {
    let mut rate = 120e6;
    if s.colour {
        rate *= 0.5;
    }
    if s.rig.is_some() {
        rate *= 0.6;
    }
    rate
}

/// Checks every frame's pooled IFS (building and convergence) and summarises the scene, with
/// no command-line overrides (see [`summarize_with`]).
///
/// # Errors
/// As [`summarize_with`].
pub fn summarize(scene: &Scene) -> Result<Summary> {
    summarize_with(scene, &super::Overrides::default())
}

/// Checks every frame's pooled IFS (building and convergence), the jobs' meshes and the
/// frame's memory against the budget (`overrides.max_memory` or the default), which is what
/// `render` refuses before it starts, and summarises the scene.
///
/// # Errors
/// The first frame whose IFS cannot be built or diverges, naming its time and curves; a job
/// whose mesh does not load; [`crate::Error::Budget`] for a frame over the memory budget.
pub fn summarize_with(scene: &Scene, overrides: &super::Overrides) -> Result<Summary> {
    super::check_jobs(scene)?;
    let mut warnings = WarningLog::default();
    if !scene.curves().is_empty() {
        for i in 0..scene.frame_count() {
            crate::interrupt::check()?;
            let frame_warnings = if scene.camera().is_some() {
                frame_ifs::<SpaceCurve>(scene, i).map(|g| g.warnings)
            } else {
                frame_ifs::<QuadBezier>(scene, i).map(|g| g.warnings)
            };
            for w in frame_warnings.map_err(|e| super::locate_divergence(scene, e))? {
                warnings.add(&w);
            }
        }
    }
    let frames = scene.frame_count();
    let c = &scene.canvas();
    // The figure the memory budget checks: the cloud panel only, at this machine's threads.
    let settings = if scene.curves().is_empty() {
        None
    } else {
        Some(super::frame_settings(scene, overrides)?)
    };
    if let Some(s) = &settings {
        check_memory(s)?;
    }
    let histogram_memory = settings.as_ref().map_or(0, histogram_memory);
    let filter_memory = settings.as_ref().map_or(0, filter_memory);
    let total_points = scene.render().points.saturating_mul(frames as u64);
    let points_per_second = settings.as_ref().map_or(0.0, chaos_rate);
    let threads = settings.as_ref().map_or(1, |s| s.threads.max(1));
    let estimated_seconds = if points_per_second > 0.0 {
        total_points as f64 / (points_per_second * threads as f64)
    } else {
        0.0
    };
    let light = settings.as_ref().and_then(|s| {
        s.light.as_ref().map(|l| LightSummary {
            volume: l.volume,
            voxels: l.cells(&s.view),
            octaves: l.octaves,
        })
    });
    Ok(Summary {
        path: scene.path().display().to_string(),
        frames,
        duration: scene.duration(),
        fps: scene.fps(),
        curves: scene.curves().len(),
        maps: 2 * super::frames::curve_origins(scene).len(),
        curve_details: scene
            .curves()
            .iter()
            .map(|c| CurveSummary {
                name: c.name.clone(),
                keyframes: c.track.times().len(),
                weight: c.weight,
            })
            .collect(),
        size: [c.width, c.height],
        supersample: c.supersample,
        points_per_frame: scene.render().points,
        total_points,
        histogram_memory,
        filter_memory,
        estimated_seconds,
        points_per_second,
        threads,
        light,
        warnings: warnings.entries(),
        jobs: scene
            .jobs()
            .iter()
            .map(|j| JobSummary {
                tag: j.spec().tag(),
                mesh: j.spec().mesh.clone(),
                method: j.spec().method.as_str().to_string(),
            })
            .collect(),
    })
}

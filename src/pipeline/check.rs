//! What `nimbus check` reports: a scene's size and cost, after checking every frame's IFS.

use serde::Serialize;

use super::frames::frame_ifs;
use super::warnings::{WarningEntry, WarningLog};
use crate::Result;
use crate::geom::QuadBezier;
use crate::geom::space::SpaceCurve;
use crate::render::histogram_memory;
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

/// Checks every frame's pooled IFS (building and convergence) and summarises the scene.
///
/// # Errors
/// The first frame whose IFS cannot be built or diverges, naming its time and curves.
pub fn summarize(scene: &Scene) -> Result<Summary> {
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
        Some(super::frame_settings(scene, &super::Overrides::default())?)
    };
    let histogram_memory = settings.as_ref().map_or(0, histogram_memory);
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
        total_points: scene.render().points.saturating_mul(frames as u64),
        histogram_memory,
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

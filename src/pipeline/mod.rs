//! Scene to files: which frames to render, with which settings, and where they go.
//!
//! This is the orchestration the `render` and `watch` subcommands share; it reports through a
//! [`Reporter`] so the library never touches a terminal. `animation` renders frame sequences
//! and GIFs, `farm` holds what render farms and resumed renders need, `storyboard` the paper's
//! figure layout.

use std::path::Path;

use crate::pixmap::Image;
use crate::render::{FrameSettings, FrameStats, Progress};
use crate::scene::Scene;
use crate::style::Layout;
use crate::{Error, Result, Setting};

mod animation;
pub mod benchmark;
mod check;
mod farm;
mod frames;
mod jobs;
mod light;
pub mod measure;
mod parts;
mod scheduler;
mod space;
mod storyboard;
mod turntable;
mod warnings;

pub use animation::{OutputOptions, RenderReport, frames_in_parallel, render_animation};
pub use check::{
    CurveSummary, JobSummary, LightSummary, Summary, chaos_rate, summarize, summarize_with,
};
pub use farm::{DEFAULT_MAX_DISK, check_disk, frame_key, parse_shard, parse_share, shard_range};
pub use frames::{
    FrameGeometry, SceneCurve, animation_sample, curves_at, frame_ifs, locate_divergence,
    resolve_view,
};
pub use jobs::{
    DEFAULT_JOB_VIEWS, JobReport, check_jobs, load_job_mesh, run_job, run_job_with_views, run_jobs,
    run_jobs_with_views,
};
pub use light::{resolve_light, write_frame_volume};
pub use parts::{MergeReport, merge_parts, part_file_name, render_part};
pub use scheduler::{SCHEDULER_VARIABLES, resolve_shard};
pub use space::{
    DEFAULT_AZIMUTH, DEFAULT_ELEVATION, DEFAULT_FOV, attractor_sphere, resolve_rig,
    write_attractor_points,
};
pub use storyboard::render_storyboard;
pub use turntable::{MAX_TURNTABLE_FRAMES, turntable_view, write_turntable};
pub use warnings::{Warning, WarningEntry, WarningKind, WarningLog};

/// Which frames of an animation to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameSelection {
    /// Every frame.
    #[default]
    All,
    /// Frames `start..end` (half-open, 0-based); `end` is clamped to the frame count.
    Range {
        /// First frame.
        start: usize,
        /// One past the last frame.
        end: usize,
    },
}

impl FrameSelection {
    /// Parses `A..B` (half-open), `A..=B` (inclusive), `A..` (to the end) or a single `N`.
    ///
    /// # Errors
    /// [`crate::Failure::Usage`] for anything else or an empty range.
    pub fn parse(s: &str) -> Result<FrameSelection> {
        let bad = || {
            Error::Base(crate::Failure::Option {
                option: Setting::Frames,
                message: format!(
                    "expects A..B, A..=B, A.. or N (0-based frame indices), got `{s}`"
                ),
            })
        };
        let num = |t: &str| t.trim().parse::<usize>().map_err(|_| bad());
        let (start, end) = if let Some((a, b)) = s.split_once("..=") {
            (num(a)?, num(b)?.checked_add(1).ok_or_else(bad)?)
        } else if let Some((a, b)) = s.split_once("..") {
            (
                num(a)?,
                if b.trim().is_empty() {
                    usize::MAX
                } else {
                    num(b)?
                },
            )
        } else {
            let n = num(s)?;
            (n, n + 1)
        };
        if start >= end {
            return Err(Error::Base(crate::Failure::Option {
                option: Setting::Frames,
                message: format!("{s} selects no frame"),
            }));
        }
        Ok(FrameSelection::Range { start, end })
    }

    /// A single frame.
    pub fn single(i: usize) -> FrameSelection {
        FrameSelection::Range {
            start: i,
            end: i + 1,
        }
    }

    /// The selected frame indices of an animation of `count` frames.
    ///
    /// # Errors
    /// [`crate::Failure::Usage`] when the selection starts past the last frame.
    pub fn indices(&self, count: usize) -> Result<std::ops::Range<usize>> {
        match *self {
            FrameSelection::All => Ok(0..count),
            FrameSelection::Range { start, end } => {
                if start >= count {
                    Err(Error::Base(crate::Failure::Usage(format!(
                        "frame {start} does not exist: the animation has {count} frame{} (0..{count})",
                        if count == 1 { "" } else { "s" }
                    ))))
                } else {
                    Ok(start..end.min(count))
                }
            }
        }
    }
}

/// Overrides of scene settings from the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Seed.
    pub seed: Option<u64>,
    /// Points per frame.
    pub points: Option<u64>,
    /// Output size.
    pub size: Option<(u32, u32)>,
    /// Worker threads.
    pub threads: Option<usize>,
    /// Histogram memory budget in bytes.
    pub max_memory: Option<u64>,
    /// Layout (the storyboard forces side-by-side).
    pub layout: Option<Layout>,
}

/// The number of threads to use when none is given: the machine's parallelism.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The most worker threads a render uses: the machine's parallelism. More threads than cores
/// only add per-thread histograms and contention (the pixels never depend on the count).
pub fn max_threads() -> usize {
    default_threads()
}

/// `requested` threads capped at [`max_threads`], with the warning to print when it was cut.
pub fn cap_threads(requested: usize) -> (usize, Option<String>) {
    let max = max_threads();
    if requested > max {
        (
            max,
            Some(format!(
                "--threads {requested} is more than this machine's {max} cores; using {max}"
            )),
        )
    } else {
        (requested.max(1), None)
    }
}

/// Resolves a scene and overrides into frame settings (the view fitted once for the whole
/// animation).
///
/// # Errors
/// [`Error::Geom`] when a sampled frame's IFS diverges while fitting the view.
pub fn frame_settings(scene: &Scene, o: &Overrides) -> Result<FrameSettings> {
    // The flags pass the checks the scene's own values passed.
    if let Some((w, h)) = o.size {
        crate::scene::check_size(w, h).map_err(|e| {
            Error::Base(crate::Failure::Option {
                option: Setting::Size,
                message: e.to_string(),
            })
        })?;
    }
    if let Some(p) = o.points {
        crate::scene::check_points(p)
            .map_err(|e| Error::Base(crate::Failure::Usage(format!("--iterations: {e}"))))?;
    }
    let (width, height) = o
        .size
        .unwrap_or((scene.canvas().width, scene.canvas().height));
    let layout = o.layout.unwrap_or(scene.canvas().layout);
    let (view, rig) = match scene.camera() {
        // A 3-D scene has no view window; the curves panel projects through the camera.
        Some(spec) => (
            crate::render::ViewWindow::from_centre_width(glam::DVec2::ZERO, 1.0, 1, 1),
            Some(
                resolve_rig(scene, spec, width, height, layout)
                    .map_err(|e| locate_divergence(scene, e))?,
            ),
        ),
        None => (
            resolve_view(scene, width, height, layout).map_err(|e| locate_divergence(scene, e))?,
            None,
        ),
    };
    let light = scene
        .light()
        .map(|spec| resolve_light(scene, spec, view.size().x))
        .transpose()
        .map_err(|e| locate_divergence(scene, e))?;
    Ok(FrameSettings {
        width,
        height,
        supersample: scene.canvas().supersample,
        points: o.points.unwrap_or(scene.render().points),
        seed: o.seed.unwrap_or(scene.render().seed),
        threads: cap_threads(o.threads.unwrap_or_else(default_threads)).0,
        warmup: scene.render().warmup,
        tone: scene.render().tone,
        layout,
        view,
        background: scene.canvas().background,
        foreground: scene.canvas().foreground,
        max_memory: o.max_memory.unwrap_or(crate::render::DEFAULT_MAX_MEMORY),
        vibrancy: scene.render().vibrancy,
        density_filter: scene.render().density_filter,
        transparent: scene.canvas().transparent,
        depth: scene.canvas().depth,
        colour: scene.has_colour(),
        rig,
        light,
        share: crate::render::ChunkShare::WHOLE,
    })
}

/// Receives what a render does, for a progress bar or a log.
pub trait Reporter: Progress {
    /// A warning about a frame (a long render repeats it for many frames: see
    /// [`WarningLog`] to report each (kind, curve) once).
    fn warn(&self, _warning: &Warning) {}
    /// A frame was written.
    fn frame_done(&self, _index: usize, _path: &Path, _stats: &FrameStats) {}
}

/// A reporter that reports nothing and never cancels.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;
impl Progress for Silent {}
impl Reporter for Silent {}

/// Renders frame `i` of `scene` into an image.
///
/// # Errors
/// [`Error::Geom`] when the frame's IFS diverges; the errors of [`render_frame`].
pub fn render_scene_frame(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<(Image, FrameStats)> {
    #[cfg(test)]
    inject_fault(scene);
    let frame = animation::chaos_frame(scene, settings, i, reporter)?;
    let mut stats = frame.stats;
    let start = std::time::Instant::now();
    let (image, lit) = frame.drawn.compose(&frame.sketch, settings);
    stats.tone = start.elapsed();
    stats.lit_pixels = lit;
    Ok((image, stats))
}

/// The seed of a scene whose every render panics, in the library's own test build only: the
/// watch and the preview server must survive a render that panics whatever the cause, and their
/// tests need one that does not hang on a bug that will be fixed. A seed, not a global switch,
/// so the tests running beside it in the same process are not touched.
#[cfg(test)]
pub(crate) const PANIC_SEED: u64 = 0x0bad_5eed;

#[cfg(test)]
fn inject_fault(scene: &Scene) {
    assert!(
        scene.render().seed != PANIC_SEED,
        "a fault injected for a test"
    );
}

/// [`frame_ifs`], its warnings handed to `reporter`.
fn reported_frame_ifs<C: SceneCurve>(
    scene: &Scene,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<FrameGeometry<C>> {
    let g = frame_ifs::<C>(scene, i).map_err(|e| locate_divergence(scene, e))?;
    for w in &g.warnings {
        reporter.warn(w);
    }
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_frames_only_when_chunks_are_few() {
        assert!(frames_in_parallel(200_000, 2, 10));
        assert!(!frames_in_parallel(200_000, 2, 1));
        assert!(!frames_in_parallel(200_000, 1, 10));
        assert!(!frames_in_parallel(20_000_000, 2, 10));
    }

    #[test]
    fn shards_are_contiguous_and_cover_everything() {
        for n in 1..6 {
            let mut next = 3;
            for i in 1..=n {
                let r = shard_range(3..20, (i, n));
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, 20);
        }
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        for bad in ["0/3", "4/3", "1/0", "x", "1-2"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn option_errors_name_the_option_not_a_flag() {
        let e = FrameSelection::parse("5..2").unwrap_err();
        assert!(matches!(
            e,
            Error::Base(crate::Failure::Option {
                option: crate::Setting::Frames,
                ..
            })
        ));
        assert_eq!(e.to_string(), "frames 5..2 selects no frame");
        assert_eq!(e.exit_code(), 2);
        let e = parse_shard("4/3").unwrap_err();
        assert!(!e.to_string().contains("--"), "{e}");
        assert_eq!(
            Error::Base(crate::Failure::Internal("x".into())).exit_code(),
            1
        );
    }

    #[test]
    fn frame_ranges_parse_like_rust() {
        assert_eq!(
            FrameSelection::parse("2..5").unwrap(),
            FrameSelection::Range { start: 2, end: 5 }
        );
        assert_eq!(
            FrameSelection::parse("2..=5").unwrap(),
            FrameSelection::Range { start: 2, end: 6 }
        );
        assert_eq!(
            FrameSelection::parse("7").unwrap(),
            FrameSelection::single(7)
        );
        assert_eq!(
            FrameSelection::parse("3..").unwrap().indices(10).unwrap(),
            3..10
        );
        for bad in ["5..2", "3..3", "a..b", "", "-1..2"] {
            assert!(FrameSelection::parse(bad).is_err(), "{bad}");
        }
        assert!(FrameSelection::single(10).indices(10).is_err());
        assert_eq!(
            FrameSelection::parse("8..20").unwrap().indices(10).unwrap(),
            8..10
        );
    }
}

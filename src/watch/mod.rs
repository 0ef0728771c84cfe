//! Watch mode: re-render a scene's preview on every save, fast, and survive bad edits.
//!
//! Editors save in place, by writing a temporary file and renaming it over the original, or by
//! deleting and recreating: a watch on the file itself follows the old inode and misses every
//! rename-over save after the first. So the *parent directories* of the watched files are
//! watched non-recursively and events are filtered by path; the set of watched files is
//! recomputed from each freshly parsed scene. nimbus's own outputs and temporary files never
//! match the filter, so an output directory inside the watched one cannot cause a render loop.
//!
//! Each relevant event bumps a generation counter; the render in progress polls it between
//! chunks and stops, and the worker always takes the newest request: after a burst of saves the
//! last state is rendered and intermediate ones may be skipped.

mod jobs;
pub mod serve;
mod watcher;

pub use jobs::JobCache;
pub use watcher::dependencies;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use notify_debouncer_full::DebounceEventResult;

use watcher::{AnyDebouncer, changed_files, update_watches};

use crate::files::prepare_dir;
use crate::output::{PngCompression, write_png};
use crate::pipeline::{
    FrameSelection, OutputOptions, Overrides, Reporter, Warning, frame_settings, render_animation,
    render_scene_frame,
};
use crate::render::{FrameSettings, Progress};
use crate::scene::{Scene, load_scene};
use crate::{Error, Result};

/// Fewest points of the quick preview.
pub const MIN_PREVIEW_POINTS: u64 = 200_000;
/// Default debounce: short, so most of the latency budget is left for the render.
pub const DEFAULT_DEBOUNCE: Duration = Duration::from_millis(40);

/// What to watch and render.
#[derive(Debug, Clone)]
pub struct WatchOptions {
    /// The scene file.
    pub scene: PathBuf,
    /// Output directory: `preview.png`, and the frames with `all`.
    pub out_dir: PathBuf,
    /// Rendering overrides (the same flags as `render`).
    pub overrides: Overrides,
    /// The time of the previewed frame (default: the last frame).
    pub time: Option<f64>,
    /// Re-render the whole animation after each refined preview.
    pub all: bool,
    /// Use the polling watcher (network file systems).
    pub poll: bool,
    /// Debounce timeout.
    pub debounce: Duration,
}

/// Which pass of a rebuild wrote the preview.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// The fast, noisier first pass.
    Quick,
    /// The refined pass at the scene's full point count.
    Full,
}

/// Receives what the watch does: one status line per event, and errors that do not stop it.
/// The hooks with a default let the preview server follow each rebuild; `version` numbers a
/// rebuild and grows with every one.
pub trait WatchReporter: Sync {
    /// A status line ("what changed, what was rendered, how long it took").
    fn status(&self, line: &str);
    /// A scene or render error; the watch goes on.
    fn error(&self, err: &Error);
    /// A warning about the scene.
    fn warn(&self, _message: &str) {}
    /// A rebuild parsed and validated the scene; `preview` is its quick-preview quality.
    fn scene(&self, _version: u64, _scene: &Arc<Scene>, _preview: &FrameSettings) {}
    /// A rebuild wrote the preview file at `path`.
    fn preview(&self, _stage: Stage, _frame: usize, _time: f64, _version: u64, _path: &Path) {}
    /// A rebuild's segmentation jobs finished; `images` are the pictures of all of them.
    fn jobs(&self, _version: u64, _images: &[PathBuf]) {}
}

/// The preview file in the output directory.
pub fn preview_path(out_dir: &Path) -> PathBuf {
    out_dir.join("preview.png")
}

/// Cancels a render when a newer request arrives or the watch stops.
struct Generation<'a> {
    current: &'a AtomicU64,
    mine: u64,
    stop: &'a AtomicBool,
    reporter: &'a dyn WatchReporter,
}

impl Generation<'_> {
    fn stale(&self) -> bool {
        self.current.load(Ordering::Relaxed) != self.mine || self.stop.load(Ordering::Relaxed)
    }
}

impl Progress for Generation<'_> {
    fn cancelled(&self) -> bool {
        self.stale()
    }
}

impl Reporter for Generation<'_> {
    fn warn(&self, warning: &Warning) {
        self.reporter.warn(&warning.to_string());
    }
}

/// Watches `opts.scene` until `stop` is set, rendering on every change (and once at start).
///
/// # Errors
/// Only a failure to set up the watcher or the output directory; every scene or render error
/// is reported through `reporter` and the watch goes on.
pub fn run_watch(
    opts: &WatchOptions,
    reporter: &dyn WatchReporter,
    stop: &AtomicBool,
) -> Result<()> {
    prepare_dir(&opts.out_dir)?;
    let (tx, rx) = mpsc::channel::<DebounceEventResult>();
    let mut debouncer = AnyDebouncer::new(opts.poll, opts.debounce, tx)?;
    let mut deps = dependencies(&opts.scene, None);
    let mut watched: BTreeSet<PathBuf> = BTreeSet::new();
    update_watches(&mut debouncer, &deps, &mut watched)?;

    let generation = AtomicU64::new(0);
    let (work_tx, work_rx) = mpsc::channel::<(u64, String)>();
    std::thread::scope(|scope| -> Result<()> {
        let generation = &generation;
        scope.spawn(move || {
            let mut jobs = JobCache::default();
            while let Ok(mut request) = work_rx.recv() {
                // Only the newest request matters.
                while let Ok(newer) = work_rx.try_recv() {
                    request = newer;
                }
                let (mine, cause) = request;
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                let g = Generation {
                    current: generation,
                    mine,
                    stop,
                    reporter,
                };
                // Whatever a save holds, a render that panics must not end the watch: the
                // panic is reported like any failed render and the last good preview stays.
                let rebuilt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    rebuild(opts, &cause, &g, &mut jobs);
                }));
                if let Err(payload) = rebuilt {
                    // The cache may be half-updated: every job runs again next time.
                    jobs = JobCache::default();
                    reporter.error(&panicked(payload.as_ref()));
                    reporter.status(&format!(
                        "{cause}: render failed; the last good preview stays"
                    ));
                }
            }
        });
        let request = |cause: String| {
            let g = generation.fetch_add(1, Ordering::Relaxed) + 1;
            let _ = work_tx.send((g, cause));
        };
        request("start".into());
        while !stop.load(Ordering::Relaxed) {
            let batch = match rx.recv_timeout(Duration::from_millis(50)) {
                Ok(b) => b,
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            };
            let changed = changed_files(batch, &deps, reporter);
            if changed.is_empty() {
                continue;
            }
            // The watched set follows the freshly parsed scene.
            let scene = load_scene(&opts.scene).ok();
            let new_deps = dependencies(&opts.scene, scene.as_ref());
            if new_deps != deps {
                deps = new_deps;
                update_watches(&mut debouncer, &deps, &mut watched)?;
            }
            request(format!("{} changed", changed.join(", ")));
        }
        generation.fetch_add(1, Ordering::Relaxed);
        drop(work_tx);
        Ok(())
    })
}

/// The error a render that panicked is reported as: a bug, with the panic's message.
pub(crate) fn panicked(payload: &(dyn std::any::Any + Send)) -> Error {
    let message = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into());
    Error::Base(crate::Failure::Internal(format!(
        "the render panicked ({message}); this is a bug in nimbus, please report it with the scene"
    )))
}

/// One rebuild: parse, quick preview, refined preview, and the whole animation with `all`.
fn rebuild(opts: &WatchOptions, cause: &str, g: &Generation<'_>, jobs: &mut JobCache) {
    let start = Instant::now();
    let scene = match load_scene(&opts.scene).map_err(Error::from) {
        Ok(s) => Arc::new(s),
        Err(Error::Base(crate::Failure::Read { source, .. }))
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            g.reporter.status(&format!(
                "{cause}: {} is missing; waiting for it to reappear",
                opts.scene.display()
            ));
            return;
        }
        Err(e) => {
            g.reporter.error(&e);
            g.reporter.status(&format!(
                "{cause}: scene has errors; the last good preview stays"
            ));
            return;
        }
    };
    let result = refresh(opts, &scene, cause, start, g, jobs);
    match result {
        Ok(line) => g.reporter.status(&line),
        // Ctrl-C stops a render too: only a newer save supersedes it.
        Err(Error::Base(crate::Failure::Interrupted)) if g.stop.load(Ordering::Relaxed) => {
            g.reporter.status(&format!("{cause}: render stopped"));
        }
        Err(Error::Base(crate::Failure::Interrupted)) => g
            .reporter
            .status(&format!("{cause}: superseded by a newer change")),
        Err(e) => {
            g.reporter.error(&e);
            g.reporter.status(&format!(
                "{cause}: render failed; the last good preview stays"
            ));
        }
    }
}

/// The renders of one rebuild of a valid scene: the quick preview, the refined one, the
/// changed segmentation jobs and, with `all`, the whole animation; returns the status line.
fn refresh(
    opts: &WatchOptions,
    scene: &Arc<Scene>,
    cause: &str,
    start: Instant,
    g: &Generation<'_>,
    jobs: &mut JobCache,
) -> Result<String> {
    // The output directory may have been removed since the last render.
    prepare_dir(&opts.out_dir)?;
    if scene.curves().is_empty() {
        // Segmentation jobs alone: nothing to preview.
        let (run, unchanged) = jobs.run_changed(scene, &opts.out_dir, &|| g.stale())?;
        return Ok(format!(
            "{cause}: segmentation: {run} job{} re-run, {unchanged} unchanged",
            if run == 1 { "" } else { "s" }
        ));
    }
    let settings = frame_settings(scene, &opts.overrides)?;
    let frame = opts
        .time
        .map_or(scene.frame_count() - 1, |t| scene.nearest_frame(t));
    // A lit preview also draws on a coarser volume (half the voxels along each side).
    let preview = FrameSettings {
        points: (settings.points / 10)
            .max(MIN_PREVIEW_POINTS)
            .min(settings.points),
        light: settings.light.as_ref().map(|l| l.coarser(l.volume / 2)),
        ..settings.clone()
    };
    g.reporter.scene(g.mine, scene, &preview);
    let path = preview_path(&opts.out_dir);
    let write = |s: &FrameSettings, stage: Stage| -> Result<()> {
        let (image, _) = render_scene_frame(scene, s, frame, g)?;
        if g.stale() {
            return Err(Error::Base(crate::Failure::Interrupted));
        }
        write_png(&path, &image, PngCompression::Fast)?;
        g.reporter
            .preview(stage, frame, scene.frame_time(frame), g.mine, &path);
        Ok(())
    };
    write(&preview, Stage::Quick)?;
    let quick = start.elapsed();
    let mut line = format!(
        "{cause}: preview of frame {frame} (t = {:.2} s) in {:.0} ms",
        scene.frame_time(frame),
        quick.as_secs_f64() * 1e3
    );
    if preview.points < settings.points || preview.light != settings.light {
        write(&settings, Stage::Full)?;
        line += &format!(", refined in {:.0} ms", start.elapsed().as_secs_f64() * 1e3);
    } else {
        // The quick preview was already at full quality: say so, for whoever waits for it.
        let time = scene.frame_time(frame);
        g.reporter.preview(Stage::Full, frame, time, g.mine, &path);
    }
    if !scene.jobs().is_empty() || !scene.measure_jobs().is_empty() {
        let (run, unchanged) = jobs.run_changed(scene, &opts.out_dir, &|| g.stale())?;
        g.reporter.jobs(g.mine, &jobs.images(scene));
        line += &format!(
            ", jobs: {run} job{} re-run, {unchanged} unchanged",
            if run == 1 { "" } else { "s" }
        );
    }
    if opts.all {
        let out = OutputOptions::new(opts.out_dir.clone(), true, false, PngCompression::Small);
        let r = render_animation(scene, &settings, FrameSelection::All, &out, g)?;
        line += &format!(
            ", {} frames in {:.2} s",
            r.frames.len(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(line)
}

#[cfg(test)]
mod tests;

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

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use notify::{PollWatcher, RecommendedWatcher, RecursiveMode};
use notify_debouncer_full::{DebounceEventResult, Debouncer, NoCache, RecommendedCache};

use crate::output::{PngCompression, write_image};
use crate::pipeline::{
    FrameSelection, OutputOptions, Overrides, Reporter, frame_settings, prepare_dir,
    render_animation, render_scene_frame,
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

/// Receives what the watch does: one status line per event, and errors that do not stop it.
pub trait WatchReporter: Sync {
    /// A status line ("what changed, what was rendered, how long it took").
    fn status(&self, line: &str);
    /// A scene or render error; the watch goes on.
    fn error(&self, err: &Error);
    /// A warning about the scene.
    fn warn(&self, _message: &str) {}
}

/// The preview file in the output directory.
pub fn preview_path(out_dir: &Path) -> PathBuf {
    out_dir.join("preview.png")
}

/// Either kind of debounced watcher.
enum AnyDebouncer {
    Native(Debouncer<RecommendedWatcher, RecommendedCache>),
    Poll(Debouncer<PollWatcher, NoCache>),
}

impl AnyDebouncer {
    fn new(
        poll: bool,
        debounce: Duration,
        tx: mpsc::Sender<DebounceEventResult>,
    ) -> Result<AnyDebouncer> {
        let setup = |e: notify::Error| Error::Usage(format!("cannot set up the file watcher: {e}"));
        if poll {
            let config = notify_debouncer_full::Config::default()
                .with_timeout(debounce)
                .with_notify_config(
                    notify::Config::default()
                        .with_poll_interval(Duration::from_millis(100))
                        .with_compare_contents(true),
                );
            notify_debouncer_full::new_debouncer_opt::<_, PollWatcher, NoCache>(config, tx, NoCache)
                .map(AnyDebouncer::Poll)
                .map_err(setup)
        } else {
            notify_debouncer_full::new_debouncer(debounce, None, tx)
                .map(AnyDebouncer::Native)
                .map_err(setup)
        }
    }

    fn watch(&mut self, dir: &Path) -> notify::Result<()> {
        match self {
            AnyDebouncer::Native(d) => d.watch(dir, RecursiveMode::NonRecursive),
            AnyDebouncer::Poll(d) => d.watch(dir, RecursiveMode::NonRecursive),
        }
    }

    fn unwatch(&mut self, dir: &Path) -> notify::Result<()> {
        match self {
            AnyDebouncer::Native(d) => d.unwatch(dir),
            AnyDebouncer::Poll(d) => d.unwatch(dir),
        }
    }
}

/// An absolute, normalised form of `p` (its directory canonicalised, so it compares with the
/// paths notify reports even while the file itself does not exist).
fn absolute(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    match (abs.parent(), abs.file_name()) {
        (Some(dir), Some(name)) => dir
            .canonicalize()
            .unwrap_or_else(|_| dir.to_path_buf())
            .join(name),
        _ => abs,
    }
}

/// The files a scene depends on: the scene itself and the meshes its segmentation jobs read.
pub fn dependencies(scene_path: &Path, scene: Option<&Scene>) -> BTreeSet<PathBuf> {
    let mut deps = BTreeSet::new();
    deps.insert(absolute(scene_path));
    if let Some(scene) = scene {
        let base = scene_path.parent().unwrap_or(Path::new("."));
        deps.extend(
            scene
                .jobs
                .iter()
                .filter_map(|j| j.mesh_path(base))
                .map(|p| absolute(&p)),
        );
    }
    deps
}

/// What each segmentation job was last run from (a hash of its parameters and its mesh's
/// bytes), so a save re-runs only the jobs whose inputs changed.
#[derive(Debug, Default)]
pub struct JobCache {
    keys: std::collections::HashMap<String, String>,
}

impl JobCache {
    /// Runs the jobs of `scene` whose inputs changed since they last ran; returns (run, unchanged).
    ///
    /// # Errors
    /// The first failing job's error (the others still count as changed next time).
    pub fn run_changed(
        &mut self,
        scene: &Scene,
        out_dir: &Path,
        stale: &dyn Fn() -> bool,
    ) -> Result<(usize, usize)> {
        let base = scene.path.parent().unwrap_or(Path::new("."));
        let (mut run, mut unchanged) = (0, 0);
        for job in &scene.jobs {
            if stale() {
                return Err(Error::Interrupted);
            }
            let params = serde_json::to_string(job).unwrap_or_default();
            let mesh = job
                .mesh_path(base)
                .map(|p| std::fs::read(p).unwrap_or_default())
                .unwrap_or_default();
            let key = crate::output::manifest::sha256_hex(&[params.as_bytes(), &mesh].concat());
            let id = format!("{}|{}", job.mesh, job.tag());
            if self.keys.get(&id) == Some(&key) {
                unchanged += 1;
                continue;
            }
            self.keys.remove(&id);
            crate::segment::job::run_specs(std::slice::from_ref(job), base, out_dir)?;
            self.keys.insert(id, key);
            run += 1;
        }
        Ok((run, unchanged))
    }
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
    fn warn(&self, message: &str) {
        self.reporter.warn(message);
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
                rebuild(opts, &cause, &g, &mut jobs);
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
            let mut changed: Vec<String> = Vec::new();
            match batch {
                Ok(events) => {
                    for ev in events {
                        if ev.need_rescan() {
                            changed.push("events were lost (rescan)".into());
                        }
                        if matches!(ev.kind, notify::EventKind::Access(_)) {
                            continue;
                        }
                        for p in &ev.paths {
                            if !crate::output::is_temp_file(p) && deps.contains(&absolute(p)) {
                                let name = p
                                    .file_name()
                                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                                if !changed.contains(&name) {
                                    changed.push(name);
                                }
                            }
                        }
                    }
                }
                Err(errors) => {
                    for e in errors {
                        reporter.error(&Error::Usage(format!("file watcher: {e}")));
                    }
                }
            }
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

/// Watches the parent directory of every dependency, and only those.
fn update_watches(
    debouncer: &mut AnyDebouncer,
    deps: &BTreeSet<PathBuf>,
    watched: &mut BTreeSet<PathBuf>,
) -> Result<()> {
    let dirs: BTreeSet<PathBuf> = deps
        .iter()
        .filter_map(|p| p.parent().map(Path::to_path_buf))
        .collect();
    for gone in watched.difference(&dirs).cloned().collect::<Vec<_>>() {
        let _ = debouncer.unwatch(&gone);
        watched.remove(&gone);
    }
    for dir in dirs.difference(watched).cloned().collect::<Vec<_>>() {
        debouncer
            .watch(&dir)
            .map_err(|e| Error::Usage(format!("cannot watch {}: {e}", dir.display())))?;
        watched.insert(dir);
    }
    Ok(())
}

/// One rebuild: parse, quick preview, refined preview, and the whole animation with `all`.
fn rebuild(opts: &WatchOptions, cause: &str, g: &Generation<'_>, jobs: &mut JobCache) {
    let start = Instant::now();
    let scene = match load_scene(&opts.scene) {
        Ok(s) => s,
        Err(Error::Read { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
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
    let result = (|| -> Result<String> {
        // The output directory may have been removed since the last render.
        prepare_dir(&opts.out_dir)?;
        let settings = frame_settings(&scene, &opts.overrides)?;
        let frame = opts
            .time
            .map_or(scene.frame_count() - 1, |t| scene.nearest_frame(t));
        let preview = FrameSettings {
            points: (settings.points / 10)
                .max(MIN_PREVIEW_POINTS)
                .min(settings.points),
            ..settings.clone()
        };
        let path = preview_path(&opts.out_dir);
        let write = |s: &FrameSettings| -> Result<()> {
            let (image, _) = render_scene_frame(&scene, s, frame, g)?;
            if g.stale() {
                return Err(Error::Interrupted);
            }
            write_image(&path, &image, PngCompression::Fast)
        };
        write(&preview)?;
        let quick = start.elapsed();
        let mut line = format!(
            "{cause}: preview of frame {frame} (t = {:.2} s) in {:.0} ms",
            scene.frame_time(frame),
            quick.as_secs_f64() * 1e3
        );
        if preview.points < settings.points {
            write(&settings)?;
            line += &format!(", refined in {:.0} ms", start.elapsed().as_secs_f64() * 1e3);
        }
        if !scene.jobs.is_empty() {
            let (run, unchanged) = jobs.run_changed(&scene, &opts.out_dir, &|| g.stale())?;
            line += &format!(
                ", segmentation: {run} job{} re-run, {unchanged} unchanged",
                if run == 1 { "" } else { "s" }
            );
        }
        if opts.all {
            let out = OutputOptions::new(opts.out_dir.clone(), true, false, PngCompression::Small);
            let r = render_animation(&scene, &settings, FrameSelection::All, &out, g)?;
            line += &format!(
                ", {} frames in {:.2} s",
                r.frames.len(),
                start.elapsed().as_secs_f64()
            );
        }
        Ok(line)
    })();
    match result {
        Ok(line) => g.reporter.status(&line),
        Err(Error::Interrupted) => g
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

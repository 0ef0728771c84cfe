//! The file-watcher plumbing: one debounced watcher (native or polling) on the parent
//! directories of a scene's dependencies, and the filter from events to changed files.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use notify::{PollWatcher, RecommendedWatcher, RecursiveMode};
use notify_debouncer_full::{DebounceEventResult, Debouncer, NoCache, RecommendedCache};

use super::WatchReporter;
use crate::scene::Scene;
use crate::{Error, Result};

/// Either kind of debounced watcher.
pub(super) enum AnyDebouncer {
    Native(Debouncer<RecommendedWatcher, RecommendedCache>),
    Poll(Debouncer<PollWatcher, NoCache>),
}

impl AnyDebouncer {
    pub(super) fn new(
        poll: bool,
        debounce: Duration,
        tx: mpsc::Sender<DebounceEventResult>,
    ) -> Result<AnyDebouncer> {
        let setup = |e: notify::Error| {
            Error::Base(crate::Failure::Internal(format!(
                "cannot set up the file watcher: {e}"
            )))
        };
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
        deps.extend(
            scene
                .jobs()
                .iter()
                .filter_map(|j| j.mesh_path())
                .chain(scene.measure_jobs().iter().filter_map(|j| j.mesh_path()))
                .map(absolute),
        );
    }
    deps
}

/// Watches the parent directory of every dependency, and only those.
pub(super) fn update_watches(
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
        debouncer.watch(&dir).map_err(|e| {
            Error::Base(crate::Failure::Internal(format!(
                "cannot watch {}: {e}",
                dir.display()
            )))
        })?;
        watched.insert(dir);
    }
    Ok(())
}

/// The names of the dependencies a batch of events touched (nimbus's own temporary files and
/// mere reads excluded), in order of first mention; watcher errors go to `reporter`.
pub(super) fn changed_files(
    batch: DebounceEventResult,
    deps: &BTreeSet<PathBuf>,
    reporter: &dyn WatchReporter,
) -> Vec<String> {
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
                    if !crate::files::is_temp_file(p) && deps.contains(&absolute(p)) {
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
                reporter.error(&Error::Base(crate::Failure::Internal(format!(
                    "file watcher: {e}"
                ))));
            }
        }
    }
    changed
}

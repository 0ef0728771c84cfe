//! What the preview server knows: the last good scene and preview, the current error, the jobs'
//! images, and a short log of events that event-stream clients follow.
//!
//! The watch thread only ever pushes into this state and notifies; it never waits on a client.
//! Each event-stream client has its own thread that sleeps on the condition variable and copies
//! the events it has not sent yet, so a client that stops reading blocks nobody but itself.

use std::collections::{BTreeMap, VecDeque};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

use serde::Serialize;

use crate::Error;
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::watch::Stage;

/// Events kept for clients that fall behind; one that misses more is re-sent the state.
const LOG_LEN: usize = 64;

/// The event-stream messages, serialised as the pinned JSON.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub(super) enum Event {
    Preview {
        stage: Stage,
        frame: usize,
        time: f64,
        version: u64,
    },
    Error {
        message: String,
        line: Option<usize>,
        column: Option<usize>,
    },
    Jobs {
        version: u64,
        jobs: Vec<JobImage>,
    },
}

/// One segmentation job's picture, as the page links it.
#[derive(Debug, Clone, Serialize)]
pub(super) struct JobImage {
    name: String,
    image: String,
}

/// The last good scene with the settings `/frame.png` renders it at.
#[derive(Clone)]
pub(super) struct SceneVersion {
    pub(super) version: u64,
    pub(super) scene: Arc<Scene>,
    pub(super) settings: FrameSettings,
}

#[derive(Default)]
struct State {
    scene: Option<SceneVersion>,
    preview_png: Option<Arc<Vec<u8>>>,
    preview: Option<Event>,
    error: Option<Event>,
    jobs: Option<Event>,
    /// Job image names (as served under `/jobs/`) and the files nimbus wrote them to.
    job_files: BTreeMap<String, PathBuf>,
    /// Sequence number of the newest event in `log`.
    seq: u64,
    log: VecDeque<(u64, String)>,
}

/// The server's shared state.
#[derive(Default)]
pub struct Live {
    state: Mutex<State>,
    changed: Condvar,
    shutdown: AtomicBool,
    /// The version of the newest good scene (read without the lock by cancellable renders).
    version: AtomicU64,
    /// Open connections.
    pub(super) connections: AtomicUsize,
}

/// Where an event-stream client stands, and what it must send next.
pub(super) enum Next {
    Events(Vec<String>),
    /// Nothing new within the wait: time for a keep-alive comment.
    Idle,
    Shutdown,
}

impl Live {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    fn push(&self, st: &mut State, event: &Event) {
        st.seq += 1;
        let json = serde_json::to_string(event).unwrap_or_default();
        st.log.push_back((st.seq, json));
        while st.log.len() > LOG_LEN {
            st.log.pop_front();
        }
        self.changed.notify_all();
    }

    /// A scene parsed and validated: later previews, frames and jobs belong to `version`.
    pub fn scene(&self, version: u64, scene: Arc<Scene>, settings: FrameSettings) {
        let mut st = self.lock();
        st.scene = Some(SceneVersion {
            version,
            scene,
            settings,
        });
        st.error = None;
        self.version.store(version, Ordering::SeqCst);
    }

    /// A preview was written with these bytes.
    pub fn preview(&self, stage: Stage, frame: usize, time: f64, version: u64, png: Vec<u8>) {
        let mut st = self.lock();
        let event = Event::Preview {
            stage,
            frame,
            time,
            version,
        };
        st.preview_png = Some(Arc::new(png));
        self.push(&mut st, &event);
        st.preview = Some(event);
    }

    /// A save that does not parse or validate, or a render that failed.
    pub fn error(&self, err: &Error) {
        let (message, at) = match err {
            Error::Scene(s) => (s.render(false), s.line_col()),
            other => (other.to_string(), None),
        };
        let event = Event::Error {
            message,
            line: at.map(|a| a.0),
            column: at.map(|a| a.1),
        };
        let mut st = self.lock();
        self.push(&mut st, &event);
        st.error = Some(event);
    }

    /// The segmentation jobs of `version` finished and wrote these images.
    pub fn jobs(&self, version: u64, images: &[PathBuf]) {
        let mut st = self.lock();
        st.job_files = images
            .iter()
            .filter_map(|p| Some((p.file_name()?.to_str()?.to_string(), p.clone())))
            .collect();
        let jobs = st
            .job_files
            .keys()
            .map(|name| JobImage {
                name: name.trim_end_matches(".png").to_string(),
                image: format!("/jobs/{}", super::http::percent_encode(name)),
            })
            .collect();
        let event = Event::Jobs { version, jobs };
        self.push(&mut st, &event);
        st.jobs = Some(event);
    }

    /// The current state as events, in the order a late client needs them, and the sequence
    /// number it continues from.
    pub(super) fn snapshot(&self) -> (Vec<String>, u64) {
        let st = self.lock();
        let events = [&st.preview, &st.error, &st.jobs]
            .into_iter()
            .flatten()
            .map(|e| serde_json::to_string(e).unwrap_or_default())
            .collect();
        (events, st.seq)
    }

    /// Waits (at most `wait`) for events after `seen`; advances `seen`.
    pub(super) fn next(&self, seen: &mut u64, wait: Duration) -> Next {
        let mut st = self.lock();
        if st.seq == *seen && !self.is_shut_down() {
            st = self
                .changed
                .wait_timeout(st, wait)
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .0;
        }
        if self.is_shut_down() {
            return Next::Shutdown;
        }
        if st.seq == *seen {
            return Next::Idle;
        }
        let oldest = st.log.front().map_or(st.seq, |e| e.0);
        let events = if *seen + 1 < oldest {
            // Fell behind the log: the state replaces the missed events.
            drop(st);
            let (events, seq) = self.snapshot();
            *seen = seq;
            return Next::Events(events);
        } else {
            st.log
                .iter()
                .filter(|e| e.0 > *seen)
                .map(|e| e.1.clone())
                .collect()
        };
        *seen = st.seq;
        Next::Events(events)
    }

    /// The newest preview's bytes.
    pub(super) fn preview_png(&self) -> Option<Arc<Vec<u8>>> {
        self.lock().preview_png.clone()
    }

    /// The newest good scene.
    pub(super) fn current_scene(&self) -> Option<SceneVersion> {
        self.lock().scene.clone()
    }

    /// The file nimbus wrote for the job image `name`, if it wrote one.
    pub(super) fn job_file(&self, name: &str) -> Option<PathBuf> {
        self.lock().job_files.get(name).cloned()
    }

    /// The version of the newest good scene.
    pub(super) fn version(&self) -> u64 {
        self.version.load(Ordering::SeqCst)
    }

    /// Ends every event stream and the accept loop.
    pub fn shut_down(&self) {
        self.shutdown.store(true, Ordering::SeqCst);
        let _st = self.lock();
        self.changed.notify_all();
    }

    /// Whether the server is stopping.
    pub fn is_shut_down(&self) -> bool {
        self.shutdown.load(Ordering::SeqCst)
    }
}

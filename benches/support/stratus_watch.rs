//! What the watch benchmarks share: the bundled stratus copied into a temporary directory,
//! watch options for a 512x512 preview, a reporter that counts finished rebuilds, and the edit
//! an author would make.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use nimbus::pipeline::Overrides;
use nimbus::watch::{DEFAULT_DEBOUNCE, WatchOptions, WatchReporter};

/// Counts status lines (one per finished or superseded rebuild).
pub struct Count {
    pub done: AtomicUsize,
}

impl WatchReporter for Count {
    fn status(&self, _line: &str) {
        self.done.fetch_add(1, Ordering::SeqCst);
    }
    fn error(&self, err: &nimbus::Error) {
        eprintln!("error: {err}");
    }
}

/// The stratus in `dir`: its path, its text and the options of a 512x512 preview into `dir/out`.
pub fn stratus(dir: &std::path::Path) -> (PathBuf, String, WatchOptions) {
    let scene = dir.join("stratus.ron");
    let original =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/stratus.ron"))
            .expect("bundled scene");
    std::fs::write(&scene, &original).expect("write scene");
    let opts = WatchOptions {
        scene: scene.clone(),
        out_dir: dir.join("out"),
        overrides: Overrides {
            size: Some((512, 512)),
            ..Overrides::default()
        },
        time: None,
        all: false,
        poll: false,
        debounce: DEFAULT_DEBOUNCE,
    };
    (scene, original, opts)
}

/// Save `i`: the top curve's middle control point moved a little, as an author would, written
/// to a temporary file that is renamed over the scene by the caller.
pub fn edit(original: &str, i: usize) -> String {
    original.replace(
        "p1: (0.0, 1.0)",
        &format!("p1: (0.0, {:.2})", 1.0 + 0.05 * (i + 1) as f64),
    )
}

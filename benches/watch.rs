//! Watch-mode latency: from a save (rename over the scene, as editors do) to a fresh
//! `preview.png`, for the bundled stratus at 512x512, over 20 saves; median and worst.
//!
//! Run: `cargo bench --bench watch`.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant, SystemTime};

use nimbus::pipeline::Overrides;
use nimbus::watch::{DEFAULT_DEBOUNCE, WatchOptions, WatchReporter, preview_path, run_watch};

struct Count {
    done: AtomicUsize,
}

impl WatchReporter for Count {
    fn status(&self, _line: &str) {
        self.done.fetch_add(1, Ordering::SeqCst);
    }
    fn error(&self, err: &nimbus::Error) {
        eprintln!("error: {err}");
    }
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = dir.path().join("stratus.ron");
    let original =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/stratus.ron"))
            .expect("bundled scene");
    std::fs::write(&scene, &original).expect("write scene");
    let opts = WatchOptions {
        scene: scene.clone(),
        out_dir: dir.path().join("out"),
        overrides: Overrides {
            size: Some((512, 512)),
            ..Overrides::default()
        },
        time: None,
        all: false,
        poll: false,
        debounce: DEFAULT_DEBOUNCE,
    };
    let preview = preview_path(&opts.out_dir);
    let count = Count {
        done: AtomicUsize::new(0),
    };
    let stop = AtomicBool::new(false);
    let mut latencies = Vec::new();
    std::thread::scope(|s| {
        s.spawn(|| run_watch(&opts, &count, &stop).expect("watch"));
        let wait = |n: usize| {
            let t = Instant::now();
            while count.done.load(Ordering::SeqCst) < n && t.elapsed() < Duration::from_secs(20) {
                std::thread::sleep(Duration::from_millis(1));
            }
        };
        wait(1);
        for i in 0..20 {
            let before = modified(&preview);
            // Move the top curve's middle control point a little, as an author would.
            let text = original.replace(
                "p1: (0.0, 1.0)",
                &format!("p1: (0.0, {:.2})", 1.0 + 0.05 * (i + 1) as f64),
            );
            let tmp = dir.path().join(".stratus.ron.swp");
            std::fs::write(&tmp, text).expect("write");
            let saved = Instant::now();
            std::fs::rename(&tmp, &scene).expect("rename");
            while modified(&preview) == before && saved.elapsed() < Duration::from_secs(20) {
                std::thread::sleep(Duration::from_micros(500));
            }
            latencies.push(saved.elapsed());
            // Let the refinement finish before the next save.
            wait(i + 2);
        }
        stop.store(true, Ordering::SeqCst);
    });
    latencies.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "save -> fresh preview.png, stratus 512x512, {} saves, debounce {} ms: median {:.0} ms, best {:.0} ms, worst {:.0} ms",
        latencies.len(),
        DEFAULT_DEBOUNCE.as_millis(),
        ms(latencies[latencies.len() / 2]),
        ms(latencies[0]),
        ms(latencies[latencies.len() - 1])
    );
}

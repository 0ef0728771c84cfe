//! Watch-mode latency: from a save (rename over the scene, as editors do) to a fresh
//! `preview.png`, for the bundled stratus at 512x512, over 20 saves; median and worst.
//!
//! Run: `cargo bench --bench watch`.

#[path = "support/stratus_watch.rs"]
mod stratus_watch;

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant, SystemTime};

use nimbus::watch::{DEFAULT_DEBOUNCE, preview_path, run_watch};
use stratus_watch::Count;

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (scene, original, opts) = stratus_watch::stratus(dir.path());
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
            let text = stratus_watch::edit(&original, i);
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

//! Preview-server latency, for the bundled stratus at 512x512:
//! - save (rename over the scene, as editors do) -> the quick `preview` event read by a
//!   connected `/events` client, over 20 saves; median and worst (target: median <= 100 ms);
//! - `/frame.png` for 20 uncached frames, request to last byte; median and worst (target:
//!   <= 150 ms), and one cached frame for comparison.
//!
//! Run: `cargo bench --bench serve`.

#[path = "support/stratus_watch.rs"]
mod stratus_watch;

use std::io::{BufRead, BufReader};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use nimbus::watch::DEFAULT_DEBOUNCE;
use nimbus::watch::serve::{Server, parse_addr, run_watch_serving};
use stratus_watch::Count;

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn summary(what: &str, mut v: Vec<Duration>) {
    v.sort();
    println!(
        "{what}: {} samples, median {:.1} ms, best {:.1} ms, worst {:.1} ms",
        v.len(),
        ms(v[v.len() / 2]),
        ms(v[0]),
        ms(v[v.len() - 1])
    );
}

/// Reads `/events` on a thread; sends (arrival, event) for each preview event.
fn listen(base: &str) -> mpsc::Receiver<(Instant, serde_json::Value)> {
    let agent: ureq::Agent = ureq::Agent::config_builder().build().into();
    let r = agent
        .get(&format!("{base}/events"))
        .call()
        .expect("GET /events");
    let (tx, rx) = mpsc::channel();
    let body = r.into_body().into_reader();
    std::thread::spawn(move || {
        for line in BufReader::new(body).lines().map_while(Result::ok) {
            if let Some(json) = line.strip_prefix("data: ") {
                let at = Instant::now();
                let v: serde_json::Value = serde_json::from_str(json).expect("JSON");
                if tx.send((at, v)).is_err() {
                    break;
                }
            }
        }
    });
    rx
}

/// Waits for the preview event of `stage` of a version newer than `after`.
fn preview_after(
    rx: &mpsc::Receiver<(Instant, serde_json::Value)>,
    after: u64,
    stage: &str,
) -> (Instant, u64) {
    loop {
        let (at, v) = rx.recv_timeout(Duration::from_secs(30)).expect("an event");
        let version = v["version"].as_u64().unwrap_or(0);
        if v["kind"] == "preview" && v["stage"] == stage && version > after {
            return (at, version);
        }
    }
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (scene, original, opts) = stratus_watch::stratus(dir.path());
    let server = Server::bind(parse_addr("127.0.0.1:0").expect("addr")).expect("bind");
    let base = server.url().trim_end_matches('/').to_string();
    let count = Count {
        done: AtomicUsize::new(0),
    };
    let stop = AtomicBool::new(false);
    let (mut events, mut frames) = (Vec::new(), Vec::new());
    let mut cached = Duration::ZERO;
    std::thread::scope(|s| {
        s.spawn(|| run_watch_serving(&opts, &count, &stop, &server).expect("watch"));
        let rx = listen(&base);
        let (_, mut version) = preview_after(&rx, 0, "full");
        for i in 0..20 {
            let text = stratus_watch::edit(&original, i);
            let tmp = dir.path().join(".stratus.ron.swp");
            std::fs::write(&tmp, text).expect("write");
            let saved = Instant::now();
            std::fs::rename(&tmp, &scene).expect("rename");
            let (at, v) = preview_after(&rx, version, "quick");
            events.push(at - saved);
            // Let the refinement finish before the next save.
            version = preview_after(&rx, v - 1, "full").1;
        }
        let agent: ureq::Agent = ureq::Agent::config_builder().build().into();
        let fetch = |frame: usize| {
            let t = Instant::now();
            let mut r = agent
                .get(&format!("{base}/frame.png?frame={frame}"))
                .call()
                .expect("GET /frame.png");
            let png = r.body_mut().read_to_vec().expect("body");
            assert!(png.starts_with(b"\x89PNG"));
            t.elapsed()
        };
        for k in 0..20 {
            frames.push(fetch(k * 5));
        }
        cached = fetch(0);
        stop.store(true, Ordering::SeqCst);
    });
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "stratus 512x512, debounce {} ms, load average {}",
        DEFAULT_DEBOUNCE.as_millis(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    summary("save -> quick preview event at an /events client", events);
    summary("/frame.png, uncached frames", frames);
    println!("/frame.png, cached: {:.1} ms", ms(cached));
}

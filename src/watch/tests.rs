//! The watch and its preview server against a render that panics (the library's test build
//! panics on [`crate::pipeline::PANIC_SEED`]): reported, the last good preview kept, and the
//! next save rendered.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::serve::{Server, parse_addr, run_watch_serving};
use super::*;
use crate::pipeline::PANIC_SEED;

#[derive(Default)]
struct Log(Mutex<Vec<String>>);

impl Log {
    fn has(&self, needle: &str) -> usize {
        self.0
            .lock()
            .unwrap()
            .iter()
            .filter(|l| l.contains(needle))
            .count()
    }
}

impl WatchReporter for Log {
    fn status(&self, line: &str) {
        self.0.lock().unwrap().push(format!("status: {line}"));
    }
    fn error(&self, err: &Error) {
        self.0.lock().unwrap().push(format!("error: {err}"));
    }
}

fn scene_text(seed: u64) -> String {
    format!(
        "Scene(canvas: (size: (32, 16), supersample: 1), render: (points: 5000, seed: {seed}),
         curves: [(name: \"a\", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),
                  (name: \"b\", keyframes: [(time: 0, p0: (0, 0), p1: (1, -1), p2: (2, 0.5))])])"
    )
}

fn wait(log: &Log, what: &str, cond: impl Fn() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "timed out waiting for {what}: {:?}",
            log.0.lock().unwrap()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Status code and body of a GET.
fn get(addr: std::net::SocketAddr, target: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(s, "GET {target} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    let mut reply = Vec::new();
    s.read_to_end(&mut reply).unwrap();
    let text = String::from_utf8_lossy(&reply).to_string();
    let status = text.get(9..12).and_then(|c| c.parse().ok()).unwrap_or(0);
    (status, text)
}

#[test]
fn a_render_that_panics_is_reported_and_the_watch_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.ron");
    std::fs::write(&scene, scene_text(1)).unwrap();
    let opts = WatchOptions {
        scene: scene.clone(),
        out_dir: dir.path().join("out"),
        overrides: crate::pipeline::Overrides::default(),
        time: None,
        all: false,
        poll: false,
        debounce: Duration::from_millis(20),
    };
    let log = Arc::new(Log::default());
    let stop = Arc::new(AtomicBool::new(false));
    let server = Arc::new(Server::bind(parse_addr("127.0.0.1:0").unwrap()).unwrap());
    let addr = server.local_addr();
    let watch = {
        let (log, stop, server) = (log.clone(), stop.clone(), server.clone());
        std::thread::spawn(move || run_watch_serving(&opts, &*log, &stop, &server))
    };
    let preview = dir.path().join("out").join("preview.png");
    wait(&log, "the first preview", || {
        log.has("preview of frame") == 1
    });
    let good = std::fs::read(&preview).unwrap();
    let save = |text: String| {
        let tmp = dir.path().join(".scene.ron.swp");
        std::fs::write(&tmp, text).unwrap();
        std::fs::rename(&tmp, &scene).unwrap();
    };

    save(scene_text(PANIC_SEED));
    wait(&log, "the panic's report", || log.has("render failed") == 1);
    assert_eq!(
        log.has("the render panicked (a fault injected for a test)"),
        1
    );
    assert_eq!(
        std::fs::read(&preview).unwrap(),
        good,
        "the last good preview stays"
    );
    // The page is told, and still serves the last good preview.
    let (status, page) = get(addr, "/");
    assert_eq!(status, 200);
    assert!(page.contains("the render panicked"), "{page}");
    let (status, _) = get(addr, "/preview.png");
    assert_eq!(status, 200);
    // A frame of the scene that panics is an error response, not an empty reply.
    let (status, body) = get(addr, "/frame.png?frame=0");
    assert_eq!(status, 500, "{body}");
    assert!(body.contains("the render panicked"), "{body}");

    // The next save renders.
    save(scene_text(2));
    wait(&log, "the preview after the panic", || {
        log.has("preview of frame") == 2
    });
    assert_ne!(std::fs::read(&preview).unwrap(), good);
    assert_eq!(get(addr, "/frame.png?frame=0").0, 200);
    stop.store(true, Ordering::SeqCst);
    assert!(watch.join().unwrap().is_ok());
}

//! `nimbus watch --serve`: the HTTP endpoints on loopback, and the page in a real browser.

mod browser;
mod http;
mod property;
mod webdriver;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::watch::Watch;

/// An agent that hands back error statuses as responses, with a bound on every exchange.
pub fn agent() -> ureq::Agent {
    ureq::Agent::config_builder()
        .http_status_as_error(false)
        .timeout_global(Some(Duration::from_secs(20)))
        .build()
        .into()
}

/// GET `url`: status, content type and body.
pub fn get(url: &str) -> (u16, String, Vec<u8>) {
    let mut r = agent()
        .get(url)
        .call()
        .unwrap_or_else(|e| panic!("GET {url}: {e}"));
    let kind = r
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or_default()
        .to_string();
    let body = r
        .body_mut()
        .with_config()
        .limit(64 << 20)
        .read_to_vec()
        .unwrap();
    (r.status().as_u16(), kind, body)
}

/// Starts `nimbus watch SCENE -o OUT --serve EXTRA...` and returns it with the page's address.
pub fn serve(scene: &Path, out: &Path, extra: &[&str]) -> (Watch, String) {
    let mut args = vec!["--serve"];
    args.extend_from_slice(extra);
    let w = Watch::start(scene, out, &args);
    w.wait("the serving line", |w| w.log().contains("serving http://"));
    let log = w.log();
    let line = log.lines().find(|l| l.starts_with("serving ")).unwrap();
    let url = line
        .trim_start_matches("serving ")
        .trim_end_matches('/')
        .to_string();
    assert!(url.starts_with("http://127.0.0.1:"), "{line}");
    (w, url)
}

/// One client of `/events`, its JSON events collected by a thread as they arrive.
pub struct Events {
    events: Arc<Mutex<Vec<Value>>>,
}

impl Events {
    pub fn connect(base: &str) -> Events {
        let r = agent()
            .get(&format!("{base}/events"))
            .config()
            .timeout_global(None)
            .build()
            .call()
            .expect("GET /events");
        assert_eq!(r.status().as_u16(), 200);
        let kind = r.headers().get("content-type").unwrap().to_str().unwrap();
        assert_eq!(kind, "text/event-stream");
        let events = Arc::new(Mutex::new(Vec::new()));
        let sink = events.clone();
        let body = r.into_body().into_reader();
        std::thread::spawn(move || {
            for line in BufReader::new(body).lines().map_while(Result::ok) {
                if let Some(json) = line.strip_prefix("data: ") {
                    let v: Value = serde_json::from_str(json).expect("an event is JSON");
                    sink.lock().unwrap().push(v);
                }
            }
        });
        Events { events }
    }

    pub fn all(&self) -> Vec<Value> {
        self.events.lock().unwrap().clone()
    }

    /// Waits (at most 20 s) for an event that satisfies `pred`; returns it.
    pub fn wait_for(&self, what: &str, pred: impl Fn(&Value) -> bool) -> Value {
        let start = Instant::now();
        loop {
            if let Some(v) = self.all().into_iter().find(&pred) {
                return v;
            }
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "timed out waiting for {what}; events: {:?}",
                self.all()
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Waits for the preview of stage `stage` of a version newer than `after`; its version.
    pub fn preview_after(&self, after: u64, stage: &str) -> u64 {
        let v = self.wait_for(&format!("a {stage} preview after version {after}"), |e| {
            e["kind"] == "preview" && e["stage"] == stage && e["version"].as_u64() > Some(after)
        });
        v["version"].as_u64().unwrap()
    }
}

/// Sends `request` as raw bytes and returns the status and body of the answer.
pub fn raw(base: &str, request: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(base.trim_start_matches("http://")).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    s.write_all(request).unwrap();
    let mut answer = Vec::new();
    let _ = s.read_to_end(&mut answer);
    let answer = String::from_utf8_lossy(&answer).into_owned();
    let status = answer
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no status in {answer:?}"));
    (status, answer)
}

/// An animation of 5 frames (fps 4 over 1 s) whose curves move, so frames differ.
pub fn animated_scene(seed: u32, size: (u32, u32)) -> String {
    format!(
        "Scene(\n    canvas: (size: ({}, {}), supersample: 1),\n    render: (points: 20000, seed: {seed}),\n    timeline: (fps: 4, duration: 1.0),\n    curves: [\n        (name: \"a\", keyframes: [\n            (time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0)),\n            (time: 1, p1: (1, 0.5)),\n        ]),\n        (name: \"b\", keyframes: [(time: 0, p0: (0, 0), p1: (1, -1), p2: (2, 0.5))]),\n    ],\n)\n",
        size.0, size.1
    )
}

/// 1-based line and column of the first `needle` in `text`.
pub fn line_col_of(text: &str, needle: &str) -> (u64, u64) {
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before[before.rfind('\n').map_or(0, |i| i + 1)..]
        .chars()
        .count()
        + 1;
    (line as u64, col as u64)
}

//! The reliability property test (`reliability::reliability_property`) extended to the preview
//! server: seeded random requests (every endpoint and method, hostile queries and paths, heads
//! cut short, oversized or garbage) between random saves (good, broken and extreme scenes).
//! Every whole request gets an answer with a known status within its bound, nothing the server
//! does is a 500 or an empty reply, the watch lives through it all, and Ctrl-C ends it with 0.

use std::io::{Read, Write};
use std::net::{Shutdown, TcpStream};
use std::time::{Duration, Instant};

use super::*;
use crate::util::*;
use crate::watch::{no_temp_files, save_by_rename};

/// Sends `request`, half-closes, and returns the status (`None`: closed without an answer) and
/// how long the answer took.
fn exchange(addr: &str, request: &[u8]) -> (Option<u16>, Duration) {
    let start = Instant::now();
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    let _ = s.write_all(request);
    let _ = s.shutdown(Shutdown::Write);
    let mut answer = Vec::new();
    let _ = s.read_to_end(&mut answer);
    let text = String::from_utf8_lossy(&answer);
    let status = text.split(' ').nth(1).and_then(|c| c.parse().ok());
    (status, start.elapsed())
}

fn pick<'a>(g: &mut Gen, items: &[&'a str]) -> &'a str {
    items[g.below(items.len())]
}

/// A random request target: an endpoint, a hostile path, or a frame with a hostile query.
fn target(g: &mut Gen) -> String {
    let values = [
        "0",
        "0.5",
        "1",
        "1.1",
        "99",
        "-1",
        "1e308",
        "-0",
        "NaN",
        "inf",
        "1e-300",
        "abc",
        "",
        "18446744073709551616",
        "4",
        "5",
        "%31",
        "%ff",
        "0x1",
    ];
    match g.below(4) {
        0 => {
            let key = pick(g, &["t", "frame", "v", "t&t", "frame&frame", ""]);
            let mut query = format!("{key}={}", pick(g, &values));
            if g.below(3) == 0 {
                query += &format!("&{}={}", pick(g, &["t", "frame"]), pick(g, &values));
            }
            format!("/frame.png?{query}")
        }
        1 => pick(
            g,
            &[
                "/%ff",
                "/%",
                "/%2",
                "/..%2f..%2fCargo.toml",
                "/jobs/%2e%2e%2fpreview.png",
                "/jobs/a%20b.png",
                "/jobs/",
                "/preview.png?x=%zz",
                "//",
                "/\u{e9}",
                "/frame.png/",
            ],
        )
        .to_string(),
        _ => pick(
            g,
            &[
                "/",
                "/index.html",
                "/preview.png",
                "/scene.json",
                "/frame.png",
                "/nothing",
            ],
        )
        .to_string(),
    }
}

/// A random request: mostly well formed, some cut short, oversized or garbage. The flag says
/// whether it is whole (and so must be answered).
fn request(g: &mut Gen) -> (Vec<u8>, bool) {
    let method = pick(g, &["GET", "GET", "HEAD", "POST", "DELETE", "get"]);
    let whole = format!(
        "{method} {} HTTP/1.1\r\nHost: x\r\n{}\r\n",
        target(g),
        pick(g, &["", "Connection: keep-alive\r\n", "X-A: \u{1}\r\n"])
    );
    match g.below(8) {
        0 => {
            let cut = g.below(whole.len());
            (whole.as_bytes()[..cut].to_vec(), false)
        }
        1 => (
            format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(20_000)).into_bytes(),
            true,
        ),
        2 => ((0..g.below(64)).map(|_| g.next() as u8).collect(), false),
        3 => (b"HEAD /events HTTP/1.1\r\n\r\n".to_vec(), true),
        _ => (whole.into_bytes(), true),
    }
}

/// A random save: a good scene, a broken one, or an extreme one `check` refuses.
fn save(g: &mut Gen, scene: &Path, seed: u32) {
    let good = animated_scene(seed, (64, 32));
    let text = match g.below(5) {
        0 => good.replace("p1: (1, 2)", "p1: (1, 2) oops"),
        1 => good.replace("fps: 4", "fps: 1e308"),
        2 => good.replace("points: 20000", "points: 0"),
        _ => good,
    };
    save_by_rename(scene, &text);
}

#[test]
fn serve_property_random_requests_between_random_saves() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "prop.ron", &animated_scene(1, (64, 32)));
    let out = dir.path().join("out");
    let (mut w, base) = serve(&scene, &out, &[]);
    let events = Events::connect(&base);
    events.preview_after(0, "full");
    let addr = base.trim_start_matches("http://").to_string();
    let mut g = Gen(24);
    for round in 0..120 {
        if g.below(10) == 0 {
            save(&mut g, &scene, round + 2);
        }
        let (bytes, whole) = request(&mut g);
        let (status, took) = exchange(&addr, &bytes);
        let shown = String::from_utf8_lossy(&bytes[..bytes.len().min(120)]).into_owned();
        // A head cut short is dropped within the head's deadline (10 s), never held.
        assert!(took < Duration::from_secs(12), "{shown:?}: {took:?}");
        if whole {
            let status = status.unwrap_or_else(|| panic!("{shown:?}: no answer"));
            assert!(
                [200, 400, 404, 405, 409, 431, 503].contains(&status),
                "{shown:?}: status {status}"
            );
        }
        assert!(w.alive(), "{shown:?} ended the watch:\n{}", w.log());
    }
    // After all that, a good save is previewed and its frames are served.
    let last = events
        .all()
        .iter()
        .filter_map(|e| e["version"].as_u64())
        .max()
        .unwrap_or(0);
    save_by_rename(&scene, &animated_scene(999, (64, 32)));
    events.preview_after(last, "full");
    assert_eq!(get(&format!("{base}/frame.png?frame=4")).0, 200);
    assert!(!w.log().contains("panicked"), "{}", w.log());
    w.interrupt();
    no_temp_files(&out);
}

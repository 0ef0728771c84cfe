//! The pinned endpoints over loopback: the page, the event stream through edits, errors and
//! fixes, the preview's bytes, frames and scene summary against `render` and `check`, and bad or
//! many clients that must not stop the server or the watch.

use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

use super::*;
use crate::util::*;
use crate::watch::{no_temp_files, save_by_rename};

#[test]
fn the_event_stream_follows_edits_errors_and_fixes() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "live.ron", &animated_scene(1, (64, 32)));
    let out = dir.path().join("out");
    let (mut w, base) = serve(&scene, &out, &[]);

    let (status, kind, page) = get(&format!("{base}/"));
    assert_eq!((status, kind.as_str()), (200, "text/html; charset=utf-8"));
    let page = String::from_utf8(page).unwrap();
    assert!(page.contains("<script>") && page.contains("EventSource"));
    assert!(
        !page.contains("http://") && !page.contains("https://"),
        "an external URL"
    );

    let events = Events::connect(&base);
    let v1 = events.preview_after(0, "full");
    // The preview's bytes are those of the file (nothing is written between two saves).
    let (status, kind, png) = get(&format!("{base}/preview.png"));
    assert_eq!((status, kind.as_str()), (200, "image/png"));
    assert_eq!(png, std::fs::read(out.join("preview.png")).unwrap());

    // An edit: a quick preview, then the full one, of a newer version.
    save_by_rename(&scene, &animated_scene(2, (64, 32)));
    let v2 = events.preview_after(v1, "quick");
    assert_eq!(events.preview_after(v1, "full"), v2);
    let edited = events.all();
    let quick = edited
        .iter()
        .position(|e| e["version"] == v2 && e["stage"] == "quick");
    let full = edited
        .iter()
        .position(|e| e["version"] == v2 && e["stage"] == "full");
    assert!(quick < full, "{edited:?}");
    let preview = edited[quick.unwrap()].clone();
    assert_eq!(
        preview["frame"], 4,
        "the last frame is previewed: {preview}"
    );
    assert_eq!(preview["time"], 1.0);

    // A broken save: an error event with the line and column, the terminal's diagnostic text.
    let broken = animated_scene(3, (64, 32)).replace("p1: (1, 2)", "p1: (1, 2) oops");
    std::fs::write(&scene, &broken).unwrap();
    let error = events.wait_for("the error event", |e| e["kind"] == "error");
    let (line, col) = line_col_of(&broken, "oops");
    assert_eq!(
        (error["line"].as_u64(), error["column"].as_u64()),
        (Some(line), Some(col))
    );
    let message = error["message"].as_str().unwrap();
    assert!(
        message.contains(&format!("live.ron:{line}:{col}")),
        "{message}"
    );
    w.wait("the diagnostic on the terminal", |w| {
        w.log().contains("scene has errors")
    });
    assert!(
        w.log().contains(message.trim_end()),
        "{message}\nlog:\n{}",
        w.log()
    );

    // A client that connects now gets the state first: the last good preview, then the error.
    let late = Events::connect(&base);
    late.wait_for("the state", |e| e["kind"] == "error");
    let first: Vec<Value> = late.all().into_iter().take(2).collect();
    assert_eq!(first[0]["kind"], "preview", "{first:?}");
    assert_eq!(first[0]["version"], v2);
    assert_eq!(first[1], error);
    // The page carries it too, for the first paint.
    let (_, _, page) = get(&format!("{base}/"));
    assert!(String::from_utf8(page).unwrap().contains("Expected comma"));

    // The fix: a new preview, to both clients.
    std::fs::write(&scene, animated_scene(4, (64, 32))).unwrap();
    let v3 = events.preview_after(v2, "full");
    assert_eq!(late.preview_after(v2, "full"), v3);
    assert!(w.alive());
    w.interrupt();
    no_temp_files(&out);
    no_temp_files(dir.path());
}

#[test]
fn frames_and_the_scene_summary_match_render_and_check() {
    let dir = tempfile::tempdir().unwrap();
    // 3e6 points: the quick preview (a tenth, 3e5) is what /frame.png renders.
    let text = animated_scene(5, (64, 32)).replace("points: 20000", "points: 3000000");
    let scene = write(dir.path(), "frames.ron", &text);
    let (w, base) = serve(&scene, &dir.path().join("out"), &[]);
    Events::connect(&base).preview_after(0, "full");

    let expected = tempfile::tempdir().unwrap();
    for (t, frame) in [("0", 0), ("0.5", 2), ("0.6", 2), ("1", 4), ("1.1", 4)] {
        let (status, kind, png) = get(&format!("{base}/frame.png?t={t}"));
        assert_eq!((status, kind.as_str()), (200, "image/png"), "t={t}");
        let served = write_bytes(expected.path(), "served.png", &png);
        // Within half a frame past the end is the last frame, for the page as for `render`;
        // rendered by its number here.
        let past_end = t.parse::<f64>().unwrap() > 1.0;
        let frame_arg = frame.to_string();
        let (flag, value) = if past_end {
            ("--frame", frame_arg.as_str())
        } else {
            ("--time", t)
        };
        let r = run(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            expected.path().to_str().unwrap(),
            flag,
            value,
            "--iterations",
            "300000",
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        let rendered = expected.path().join(format!("frames_{frame:05}.png"));
        let same = decode_png(&served) == decode_png(&rendered);
        assert!(
            same,
            "t={t}: /frame.png differs from render {flag} {value} --iterations 300000"
        );
        // By frame number, and from the cache the second time: the same bytes.
        let (_, _, by_frame) = get(&format!("{base}/frame.png?frame={frame}"));
        assert_eq!(by_frame, png, "frame={frame}");
    }
    for bad in [
        "t=-1",
        "t=abc",
        "t=NaN",
        "t=7",
        "t=1.2",
        "frame=5",
        "frame=-1",
        "t=0&frame=0",
        "",
        "v=3",
    ] {
        let (status, _, body) = get(&format!("{base}/frame.png?{bad}"));
        assert_eq!(status, 400, "?{bad}: {}", String::from_utf8_lossy(&body));
    }

    let (status, kind, json) = get(&format!("{base}/scene.json"));
    assert_eq!((status, kind.as_str()), (200, "application/json"));
    let served: Value = serde_json::from_slice(&json).unwrap();
    let check = run(&["check", scene.to_str().unwrap(), "--json"]);
    assert!(check.status.success(), "{}", stderr(&check));
    let checked: Value = serde_json::from_slice(&check.stdout).unwrap();
    assert_eq!(served, checked);
    assert_eq!(served["frames"], 5);
    w.interrupt();
}

fn write_bytes(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn bad_requests_and_crowds_of_clients_stop_neither_the_server_nor_the_watch() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "crowd.ron", &animated_scene(1, (64, 32)));
    let (mut w, base) = serve(&scene, &dir.path().join("out"), &[]);
    let events = Events::connect(&base);
    let v1 = events.preview_after(0, "full");

    // Nothing outside what nimbus wrote is reachable, however the path is spelled.
    for path in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/%2e%2e%2fCargo.toml",
        "/preview.png/../../Cargo.toml",
        "/jobs/../../Cargo.toml",
        "/jobs/",
        "//etc/passwd",
        "/crowd.ron",
        "/out/preview.png",
    ] {
        let (status, answer) = raw(
            &base,
            format!("GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").as_bytes(),
        );
        assert_eq!(status, 404, "{path}: {answer}");
        assert!(
            !answer.contains("[package]") && !answer.contains("root:"),
            "{path}: {answer}"
        );
    }
    assert_eq!(raw(&base, b"GARBAGE\r\n\r\n").0, 400);
    assert_eq!(raw(&base, b"GET /\x01 HTTP/1.1\r\n\r\n").0, 400);
    assert_eq!(raw(&base, b"GET * HTTP/1.1\r\n\r\n").0, 400);
    assert_eq!(
        raw(&base, b"POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n").0,
        405
    );
    assert_eq!(get(&format!("{base}/nothing-here")).0, 404);

    // 100 connections opened and dropped: some silent, some mid-request, some mid-stream.
    let addr = base.trim_start_matches("http://").to_string();
    for i in 0..100 {
        let mut s = TcpStream::connect(&addr).unwrap();
        match i % 3 {
            0 => {}
            1 => s.write_all(b"GET /prev").unwrap(),
            _ => {
                s.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();
                let mut some = [0u8; 16];
                let _ = s.read(&mut some);
            }
        }
    }
    // A client that asks for the stream and never reads it.
    let mut deaf = TcpStream::connect(&addr).unwrap();
    deaf.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();

    // Beyond the connection limit: 503, and service again once they are gone.
    let idle: Vec<TcpStream> = (0..64)
        .map(|_| TcpStream::connect(&addr).unwrap())
        .collect();
    let (status, answer) = raw(&base, b"GET / HTTP/1.1\r\n\r\n");
    assert_eq!(status, 503, "{answer}");
    drop(idle);
    let start = Instant::now();
    while get(&format!("{base}/")).0 != 200 {
        assert!(start.elapsed() < Duration::from_secs(10), "still refused");
        std::thread::sleep(Duration::from_millis(50));
    }

    // The watch and its stream go on.
    save_by_rename(&scene, &animated_scene(2, (64, 32)));
    events.preview_after(v1, "full");
    assert!(w.alive());
    w.interrupt();
    drop(deaf);
}

#[test]
fn an_address_in_use_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "busy.ron", &animated_scene(1, (64, 32)));
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let out = dir.path().join("out");
    let r = run(&[
        "watch",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--serve",
        &addr,
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(
        stderr(&r).contains(&format!("cannot listen on {addr}")),
        "{}",
        stderr(&r)
    );
}

#[test]
fn segmentation_jobs_announce_their_images_and_only_those_are_served() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "tet.off",
        "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    );
    let job = "\n    jobs: [(mesh: \"tet.off\", method: \"bottom-up\", threshold: 0.01)],";
    let text = animated_scene(1, (64, 32)).replace("\n    curves:", &format!("{job}\n    curves:"));
    let scene = write(dir.path(), "jobs.ron", &text);
    let out = dir.path().join("out");
    // Other watch flags keep working with --serve: here the previewed time.
    let (w, base) = serve(&scene, &out, &["--time", "0.5"]);
    let events = Events::connect(&base);
    let preview = events.wait_for("a preview", |e| e["kind"] == "preview");
    assert_eq!(
        (preview["frame"].as_u64(), preview["time"].as_f64()),
        (Some(2), Some(0.5))
    );
    let jobs = events.wait_for("the jobs event", |e| e["kind"] == "jobs");
    let listed = jobs["jobs"].as_array().unwrap();
    assert_eq!(listed.len(), 1, "{jobs}");
    assert_eq!(listed[0]["name"], "tet.bottom-up");
    let image = listed[0]["image"].as_str().unwrap();
    assert_eq!(image, "/jobs/tet.bottom-up.png");
    let (status, kind, png) = get(&format!("{base}{image}"));
    assert_eq!((status, kind.as_str()), (200, "image/png"));
    assert_eq!(png, std::fs::read(out.join("tet.bottom-up.png")).unwrap());
    // Other files nimbus wrote beside it are not served: only the announced images are.
    assert!(out.join("tet.bottom-up.json").is_file());
    assert_eq!(get(&format!("{base}/jobs/tet.bottom-up.json")).0, 404);
    assert_eq!(get(&format!("{base}/jobs/preview.png")).0, 404);
    w.interrupt();
}

#[test]
fn job_images_of_meshes_named_with_spaces_and_accents_load() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "my tooth ü.off",
        "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    );
    let job = "\n    jobs: [(mesh: \"my tooth ü.off\", method: \"bottom-up\", threshold: 0.01)],";
    let text = animated_scene(1, (64, 32)).replace("\n    curves:", &format!("{job}\n    curves:"));
    let scene = write(dir.path(), "jobs.ron", &text);
    let out = dir.path().join("out");
    let (w, base) = serve(&scene, &out, &[]);
    let events = Events::connect(&base);
    let jobs = events.wait_for("the jobs event", |e| e["kind"] == "jobs");
    let listed = &jobs["jobs"][0];
    assert_eq!(listed["name"], "my tooth ü.bottom-up", "{jobs}");
    let image = listed["image"].as_str().unwrap();
    assert_eq!(image, "/jobs/my%20tooth%20%C3%BC.bottom-up.png");
    let (status, kind, png) = get(&format!("{base}{image}"));
    assert_eq!((status, kind.as_str()), (200, "image/png"));
    assert_eq!(
        png,
        std::fs::read(out.join("my tooth ü.bottom-up.png")).unwrap()
    );
    w.interrupt();
}

#[test]
fn head_requests_get_heads_only_for_errors_too() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "head.ron", &animated_scene(1, (64, 32)));
    let (w, base) = serve(&scene, &dir.path().join("out"), &[]);
    Events::connect(&base).preview_after(0, "full");
    for (target, expected) in [
        ("/", 200),
        ("/preview.png", 200),
        ("/nothing", 404),
        ("/frame.png?t=-1", 400),
        ("/frame.png?t=99", 400),
        ("/jobs/none.png", 404),
    ] {
        let (status, answer) = raw(
            &base,
            format!("HEAD {target} HTTP/1.1\r\nHost: x\r\n\r\n").as_bytes(),
        );
        assert_eq!(status, expected, "{target}: {answer}");
        let (head, body) = answer.split_once("\r\n\r\n").unwrap();
        assert!(body.is_empty(), "HEAD {target} carried a body: {body:?}");
        assert!(
            !head.contains("Content-Length: 0"),
            "{target}: the head says the GET's length"
        );
    }
    w.interrupt();
}

#[test]
fn open_hands_the_address_to_the_desktop_opener_and_its_absence_is_no_error() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "open.ron", &animated_scene(1, (64, 32)));
    // A stand-in `xdg-open` that writes down what it was asked to open.
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let asked = dir.path().join("asked.txt");
    let opener = bin.join("xdg-open");
    let script = format!("#!/bin/sh\necho \"$@\" > {}\n", asked.display());
    std::fs::write(&opener, script).unwrap();
    let mut perms = std::fs::metadata(&opener).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o755);
    std::fs::set_permissions(&opener, perms).unwrap();
    let extra = ["--serve", "--open"];
    let w =
        crate::watch::Watch::start_env(&scene, &dir.path().join("out"), &extra, &[("PATH", &bin)]);
    w.wait("the serving line", |w| w.log().contains("serving http://"));
    let url = w
        .log()
        .lines()
        .find_map(|l| l.strip_prefix("serving ").map(str::to_string))
        .unwrap();
    let start = Instant::now();
    while std::fs::read_to_string(&asked).map_or(true, |a| a.trim() != url) {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the opener was not asked for {url}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    w.interrupt();

    // No opener at all: the line, and the watch goes on.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let w = crate::watch::Watch::start_env(
        &scene,
        &dir.path().join("out2"),
        &extra,
        &[("PATH", &empty)],
    );
    w.wait("the serving line", |w| w.log().contains("serving http://"));
    w.wait("the first preview", |w| {
        w.log().contains("preview of frame")
    });
    let log = w.interrupt();
    assert!(!log.contains("error"), "{log}");
}

#[test]
fn quiet_keeps_the_serving_line_on_stdout_and_drops_the_status_lines() {
    use std::io::{BufRead, Read};
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "quiet.ron", &animated_scene(2, (32, 16)));
    let out = dir.path().join("out");
    let mut child = nimbus()
        .args(["--quiet", "watch", scene.to_str().unwrap(), "-o"])
        .arg(&out)
        .args(["--serve", "127.0.0.1:0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    assert!(line.starts_with("serving http://127.0.0.1:"), "{line:?}");
    // The page is up; the watch's own lines ("watching", previews) stay off with --quiet.
    let base = line
        .trim()
        .trim_start_matches("serving ")
        .trim_end_matches('/')
        .to_string();
    let start = Instant::now();
    while get(&format!("{base}/")).0 != 200 {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no page at {base}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(!err.contains("watching"), "{err}");
}

#[test]
fn clients_trickling_their_request_heads_cannot_hold_the_server_full() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "slow.ron", &animated_scene(1, (64, 32)));
    let (w, base) = serve(&scene, &dir.path().join("out"), &[]);
    Events::connect(&base).preview_after(0, "full");
    let addr = base.trim_start_matches("http://").to_string();
    // Every slot taken by a client that sends one byte of its head a second, well inside any
    // timeout per read, for 30 s.
    let start = Instant::now();
    let tricklers: Vec<_> = (0..64)
        .map(|_| {
            let mut s = TcpStream::connect(&addr).unwrap();
            std::thread::spawn(move || {
                for byte in b"GET / HTTP/1.1\r\nX-Slow: ".iter().cycle().take(30) {
                    if s.write_all(&[*byte]).is_err() {
                        return true; // the server hung up
                    }
                    std::thread::sleep(Duration::from_secs(1));
                }
                let mut rest = [0u8; 1];
                matches!(s.read(&mut rest), Ok(0) | Err(_))
            })
        })
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(raw(&base, b"GET / HTTP/1.1\r\n\r\n").0, 503);
    // The head's deadline (10 s at most) frees the slots while they still trickle.
    while get(&format!("{base}/")).0 != 200 {
        assert!(
            start.elapsed() < Duration::from_secs(14),
            "still refused after {:?}",
            start.elapsed()
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(start.elapsed() < Duration::from_secs(14));
    for t in tricklers {
        assert!(t.join().unwrap(), "a trickling client was never dropped");
    }
    w.interrupt();
}

//! Issue 12, what an adversarial user broke: signals, outputs that must survive a failed run,
//! unbounded inputs, panics and exit codes, numeric extremes. One test (or more) per item of
//! the issue, each small; `reliability_property` feeds every command random inputs of these
//! classes.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

use crate::util::*;

const STRATUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/stratus.ron");

fn stratus() -> PathBuf {
    PathBuf::from(STRATUS)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Waits for `child` at most `limit`; kills it and fails the test past that.
fn wait_at_most(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Runs nimbus with `args` in `dir`, failing the test when it runs past `limit`.
fn run_limited(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let mut child = nimbus()
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drain the pipes on threads, so a chatty command never blocks on a full pipe.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let o = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut v).ok();
        v
    });
    let e = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut v).ok();
        v
    });
    let status = wait_at_most(&mut child, limit, &format!("{args:?}"));
    Output {
        status,
        stdout: o.join().unwrap(),
        stderr: e.join().unwrap(),
    }
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

/// Sends `signal` (TERM, INT, HUP) to `pid` with the shell's built-in `kill`.
fn send(signal: &str, pid: u32) {
    let ok = Command::new("sh")
        .args(["-c", &format!("kill -s {signal} {pid}")])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -s {signal} {pid}");
}

fn temp_files(dir: &Path) -> Vec<String> {
    entries(dir)
        .into_iter()
        .filter(|n| n.starts_with(".nimbus-") && n.ends_with(".tmp"))
        .collect()
}

/// Starts `args` in `dir`, signals it after `after` when it is still running, and returns
/// (whether it was still running, its exit code, the time from the signal to its exit).
fn signal_after(dir: &Path, args: &[&str], signal: &str, after: Duration) -> (bool, i32, Duration) {
    let mut child = nimbus()
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    if let Some(status) = child.try_wait().unwrap() {
        return (false, status.code().unwrap_or(-1), Duration::ZERO);
    }
    send(signal, child.id());
    let t = Instant::now();
    let status = wait_at_most(&mut child, Duration::from_secs(10), "signalled command");
    (true, exit_code_of(status), t.elapsed())
}

/// The exit code, or 128 + the signal for a process a signal ended before nimbus installed
/// its handler (a signal sent in the first milliseconds of a run).
fn exit_code_of(status: ExitStatus) -> i32 {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            return 128 + sig;
        }
    }
    status.code().unwrap_or(-1)
}

// Items 1 and 3: a signal during `render --gif` keeps the previous GIF; SIGTERM and SIGHUP
// are handled like SIGINT (exit 128 + signal, no temporary file).
#[test]
fn signals_during_a_gif_render_keep_the_previous_gif_and_leave_no_temp_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    render_ok(&stratus(), &out, "48x16", "2000", &["--gif"]);
    let gif = out.join("stratus.gif");
    let before = std::fs::read(&gif).unwrap();
    for (signal, expected) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let args = [
            "render",
            STRATUS,
            "-o",
            s(&out),
            "--size",
            "48x16",
            "--iterations",
            "3e7",
            "--gif",
        ];
        let (running, code, took) =
            signal_after(dir.path(), &args, signal, Duration::from_millis(700));
        assert!(running, "the render finished before SIG{signal}");
        assert_eq!(code, expected, "SIG{signal}");
        assert!(
            took < Duration::from_secs(3),
            "SIG{signal}: exit took {took:?}"
        );
        assert_eq!(
            std::fs::read(&gif).unwrap(),
            before,
            "SIG{signal} replaced the GIF"
        );
        assert!(temp_files(&out).is_empty(), "{:?}", temp_files(&out));
    }
}

// Item 2: a frame that fails mid-animation leaves no GIF of the frames before it.
#[test]
fn a_frame_failing_mid_animation_writes_no_gif() {
    let dir = tempfile::tempdir().unwrap();
    // Contractive at t = 0, divergent at t = 1 (the maps' norms grow past 1).
    let curves = r#"(name: "wide", keyframes: [(time: 0, p0: (0, 0), p1: (0.5, 0.5), p2: (1, 0)), (time: 1, p1: (3, 1), p2: (1, 0))]),
        (name: "tall", keyframes: [(time: 0, p0: (0, 0), p1: (0.5, 0.5), p2: (0, 1)), (time: 1, p1: (1, 3), p2: (0, 1))]),"#;
    let scene = write(
        dir.path(),
        "div.ron",
        &ron_scene(
            "    timeline: (fps: 8, duration: 1),\n    view: (centre: (0, 0), width: 4),",
            curves,
        ),
    );
    let out = dir.path().join("o");
    let r = run(&[
        "render",
        s(&scene),
        "-o",
        s(&out),
        "--gif",
        "--iterations",
        "2000",
    ]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("diverges"), "{}", stderr(&r));
    assert!(!out.join("div.gif").exists(), "{:?}", entries(&out));
    assert!(temp_files(&out).is_empty());
}

// Item 4: `--resume` removes the temporary files of dead processes only.
#[test]
fn resume_removes_only_temp_files_whose_owner_is_dead() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    std::fs::create_dir(&out).unwrap();
    // A process that has exited: its pid names nobody (or, rarely, a newer process: then the
    // file is kept, which is the safe side, and the assertion below is skipped).
    let mut dead = Command::new("true").spawn().unwrap();
    let dead_pid = dead.id();
    dead.wait().unwrap();
    let live = format!(".nimbus-{}-live01.tmp", std::process::id());
    let stale = format!(".nimbus-{dead_pid}-stale1.tmp");
    let legacy = ".nimbus-abc123.tmp".to_string();
    for n in [&live, &stale, &legacy] {
        std::fs::write(out.join(n), b"partial").unwrap();
    }
    render_ok(
        &stratus(),
        &out,
        "32x16",
        "1000",
        &["--resume", "--frames", "0..2"],
    );
    assert!(out.join(&live).exists(), "removed a running process's file");
    assert!(
        out.join(&legacy).exists(),
        "removed a file whose owner is unknown"
    );
    if !Path::new(&format!("/proc/{dead_pid}")).exists() {
        assert!(!out.join(&stale).exists(), "kept a dead process's file");
    }
}

// Item 5: assemble refuses to write over its inputs or nimbus's other files there.
#[test]
fn assemble_refuses_outputs_that_are_its_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    render_ok(&stratus(), &out, "32x16", "1000", &["--frames", "0..3"]);
    let frame = out.join("stratus_00000.png");
    let before = std::fs::read(&frame).unwrap();
    for target in [frame.clone(), out.join("stratus.manifest.json")] {
        let r = run(&["assemble", s(&out), "-o", s(&target)]);
        assert_eq!(code(&r), 2, "{}", stderr(&r));
        assert!(stderr(&r).contains("would overwrite"), "{}", stderr(&r));
    }
    assert_eq!(std::fs::read(&frame).unwrap(), before);
}

// Item 6: completeness against the manifests, and frame numbers of six digits.
#[test]
fn assemble_detects_a_missing_shard_and_reads_six_digit_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    render_ok(&stratus(), &out, "32x16", "1000", &["--shard", "2/2"]);
    let r = run(&["assemble", s(&out), "-o", s(&dir.path().join("a.gif"))]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("stratus_00000.png is missing"),
        "{}",
        stderr(&r)
    );
    assert!(!dir.path().join("a.gif").exists());

    let six = dir.path().join("six");
    std::fs::create_dir(&six).unwrap();
    let png = std::fs::read(out.join("stratus_00096.png")).unwrap();
    for i in [99_998, 99_999, 100_000, 100_001] {
        std::fs::write(six.join(format!("x_{i:05}.png")), &png).unwrap();
    }
    // Hand-copied frames have no manifest to take the frame rate from: --fps gives it.
    let six_gif = dir.path().join("six.gif");
    let r = run(&["assemble", s(&six), "-o", s(&six_gif), "--fps", "24"]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    // "wrote" is a status line: stderr.
    assert!(stderr(&r).contains("(4 frames"), "{}", stderr(&r));
    assert_eq!(gif_delays(&six_gif).len(), 4);
}

/// A flat grid of `n` x `n` quads as an OBJ (2 n^2 triangles), gently curved.
fn grid_obj(n: usize) -> String {
    let mut t = String::new();
    for y in 0..=n {
        for x in 0..=n {
            let (u, v) = (x as f64 / n as f64, y as f64 / n as f64);
            t += &format!("v {u} {v} {}\n", 0.1 * (7.0 * u).sin() * (5.0 * v).cos());
        }
    }
    let id = |x: usize, y: usize| y * (n + 1) + x + 1;
    for y in 0..n {
        for x in 0..n {
            t += &format!("f {} {} {}\n", id(x, y), id(x + 1, y), id(x + 1, y + 1));
            t += &format!("f {} {} {}\n", id(x, y), id(x + 1, y + 1), id(x, y + 1));
        }
    }
    t
}

// Item 7: every long command stops within about a second of SIGINT, with exit 130.
#[test]
fn every_command_stops_soon_after_a_signal() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "grid.obj", &grid_obj(150));
    let labels: String = (0..2 * 150 * 150).map(|f| format!("{}\n", f % 7)).collect();
    write(d, "grid.seg", &labels);
    // `eval` of the 150 grid can finish right at the signal (0.3 s) on a fast machine, which
    // races the check; four times the faces keeps it running past it.
    write(d, "big.obj", &grid_obj(300));
    let big: String = (0..2 * 300 * 300).map(|f| format!("{}\n", f % 7)).collect();
    write(d, "big.seg", &big);
    let many = std::fs::read_to_string(stratus())
        .unwrap()
        .replace("fps: 24, duration: 4.0", "fps: 1e6, duration: 1.0");
    write(d, "many.ron", &many);
    let commands: Vec<Vec<&str>> = vec![
        vec!["check", "many.ron"],
        vec![
            "segment",
            "grid.obj",
            "--method",
            "watershed",
            "--smoothing",
            "1000",
            "-o",
            "seg",
        ],
        vec!["segment", "grid.obj", "--method", "bottom-up", "-o", "seg2"],
        vec![
            "view",
            "grid.obj",
            "--labels",
            "grid.seg",
            "-o",
            "v.gif",
            "--turntable",
            "64",
        ],
        vec![
            "render",
            "many.ron",
            "-o",
            "r",
            "--size",
            "32x16",
            "--iterations",
            "1000",
        ],
        vec!["eval", "big.obj", "big.seg", "big.seg"],
    ];
    let mut checked = 0;
    for args in &commands {
        let (running, code, took) = signal_after(d, args, "INT", Duration::from_millis(300));
        if !running {
            // Finished inside 0.3 s on this machine: nothing to interrupt.
            continue;
        }
        checked += 1;
        assert_eq!(code, 130, "{args:?}");
        assert!(
            took < Duration::from_millis(2500),
            "{args:?}: took {took:?}"
        );
        for sub in ["", "seg", "seg2", "r"] {
            assert!(
                temp_files(&d.join(sub)).is_empty(),
                "{args:?} left a temp file"
            );
        }
    }
    assert!(
        checked >= 3,
        "only {checked} commands ran long enough to be interrupted"
    );
}

// Item 8: inputs that are not regular files, or too large, fail fast with exit 2.
#[cfg(unix)]
#[test]
fn devices_fifos_and_huge_files_are_refused_without_reading_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::os::unix::fs::symlink("/dev/zero", d.join("z.ply")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("z.seg")).unwrap();
    let fifo_ok = Command::new("mkfifo")
        .arg(d.join("p.ron"))
        .status()
        .is_ok_and(|s| s.success());
    // A sparse 1 GiB file of zeros: nothing of it is worth reading.
    let big = std::fs::File::create(d.join("zero.ply")).unwrap();
    big.set_len(1 << 30).unwrap();
    write(d, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let mut cases = vec![
        (vec!["info", "z.ply"], "not a regular file"),
        (vec!["info", "zero.ply"], "not a PLY file"),
        (
            vec!["view", "t.obj", "--labels", "z.seg", "-o", "v.png"],
            "not a regular file",
        ),
    ];
    if fifo_ok {
        cases.push((vec!["check", "p.ron"], "not a regular file"));
    }
    for (args, needle) in cases {
        let r = run_limited(d, &args, Duration::from_secs(10));
        assert_eq!(code(&r), 2, "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(needle), "{args:?}: {}", stderr(&r));
    }
}

// Item 9: --threads is capped at the machine's cores, with a warning.
#[test]
fn threads_are_capped_and_the_cap_is_said() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "render",
        STRATUS,
        "-o",
        "o",
        "--size",
        "16x8",
        "--iterations",
        "2000",
        "--frame",
        "0",
        "--threads",
        "100000",
    ];
    let r = run_limited(dir.path(), &args, Duration::from_secs(20));
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("--threads 100000") && stderr(&r).contains("using"),
        "{}",
        stderr(&r)
    );
}

fn chain_scene(n: usize) -> String {
    let mut c = String::from(
        r#"(name: "c0", keyframes: [(time: 0, p0: (-4, 0), p1: (0, 2), p2: (4, 0))]),"#,
    );
    for i in 1..n {
        c += &format!("\n(name: \"c{i}\", copy: \"c{}\", keyframes: []),", i - 1);
    }
    ron_scene("", &c)
}

// Item 10: loading is linear and iterative: a 10,000-deep copy chain, 20,000 curves and a
// million frames check without a stack overflow or a quadratic wait.
#[test]
fn deep_copy_chains_many_curves_and_many_frames_check() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "chain.ron", &chain_scene(10_000));
    let curves: String = (0..20_000)
        .map(|i| {
            format!(
                "(name: \"c{i}\", keyframes: [(time: 0, p0: (-4, {}), p1: (0, 2), p2: (4, 0))]),\n",
                i as f64 * 1e-3
            )
        })
        .collect();
    write(d, "many.ron", &ron_scene("", &curves));
    let mil = std::fs::read_to_string(stratus())
        .unwrap()
        .replace("fps: 24, duration: 4.0", "fps: 1e6, duration: 1.0");
    write(d, "mil.ron", &mil);
    for f in ["chain.ron", "many.ron", "mil.ron"] {
        let r = run_limited(d, &["check", f], Duration::from_secs(30));
        assert_eq!(code(&r), 0, "{f}: {}", stderr(&r));
    }
}

// Item 11: --storyboard obeys --max-memory and --max-disk; --smoothing is bounded.
#[test]
fn storyboards_obey_the_budgets_and_smoothing_is_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (flag, value) in [("--max-memory", "64M"), ("--max-disk", "10M")] {
        let args = [
            "render",
            STRATUS,
            "-o",
            "o",
            "--storyboard",
            "100000",
            "--size",
            "256x64",
            flag,
            value,
        ];
        let r = run_limited(d, &args, Duration::from_secs(10));
        assert_eq!(code(&r), 2, "{}", stderr(&r));
        assert!(
            stderr(&r).contains(flag) && stderr(&r).contains("100000 rows"),
            "{}",
            stderr(&r)
        );
    }
    let args = [
        "segment",
        "synthetic:molar",
        "--method",
        "watershed",
        "--smoothing",
        "1000000000",
        "-o",
        "s",
    ];
    let r = run_limited(d, &args, Duration::from_secs(10));
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("smoothing"), "{}", stderr(&r));
}

/// A fan: one polygon of `n` sides on a wavy circle (fan-triangulated by the reader).
fn fan_obj(n: usize) -> String {
    let mut t = String::new();
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        t += &format!("v {} {} {}\n", a.cos(), a.sin(), 0.1 * (7.0 * a).sin());
    }
    t += "f";
    for i in 1..=n {
        t += &format!(" {i}");
    }
    t + "\n"
}

// Item 12: a vertex of degree 20,000 (a polygon's fan) costs no more than its faces.
#[test]
fn segmenting_a_large_fan_is_not_quadratic() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "fan.obj", &fan_obj(20_000));
    for method in ["bottom-up", "watershed"] {
        let args = ["segment", "fan.obj", "--method", method, "-o", method];
        // Minutes before; seconds now, in a debug build on a loaded machine.
        let r = run_limited(dir.path(), &args, Duration::from_secs(45));
        assert_eq!(code(&r), 0, "{method}: {}", stderr(&r));
    }
}

// Item 13: 1 px canvases, side by side and in storyboards, render without a panic.
#[test]
fn one_pixel_canvases_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    for size in ["1x1", "1x9", "9x1", "2x1"] {
        for extra in [&["--frame", "0"][..], &["--storyboard", "3"][..]] {
            let mut args = vec![
                "render",
                STRATUS,
                "-o",
                "o",
                "--size",
                size,
                "--iterations",
                "1000",
            ];
            args.extend_from_slice(extra);
            let r = run_limited(dir.path(), &args, Duration::from_secs(20));
            assert_eq!(code(&r), 0, "{args:?}: {}", stderr(&r));
            assert!(!stderr(&r).contains("panicked"), "{}", stderr(&r));
        }
    }
}

// Item 14: a closed stdout ends quietly, a full one is exit 1 with a message.
#[cfg(unix)]
#[test]
fn closed_and_full_stdout_do_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write(dir.path(), "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    for args in [vec!["check", STRATUS], vec!["info", s(&mesh)]] {
        if Path::new("/dev/full").exists() {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let r = nimbus().args(&args).stdout(full).output().unwrap();
            assert_eq!(code(&r), 1, "{args:?}: {}", stderr(&r));
            assert!(stderr(&r).contains("standard output"), "{}", stderr(&r));
            assert!(!stderr(&r).contains("panicked"), "{}", stderr(&r));
        }
        let mut child = nimbus()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let r = child.wait_with_output().unwrap();
        assert_eq!(code(&r), 0, "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).is_empty(), "{args:?}: {}", stderr(&r));
    }
}

// Item 15: a directory where an output file belongs is bad input (exit 2) naming the path.
#[test]
fn a_directory_where_an_output_file_belongs_is_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("o");
    std::fs::create_dir_all(out.join("stratus_00000.png")).unwrap();
    std::fs::create_dir_all(out.join("stratus.gif")).unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec![
            "render",
            STRATUS,
            "-o",
            "o",
            "--frame",
            "0",
            "--size",
            "16x8",
            "--iterations",
            "1000",
        ],
        vec![
            "render",
            STRATUS,
            "-o",
            "o",
            "--gif",
            "--no-png",
            "--size",
            "16x8",
            "--iterations",
            "1000",
        ],
        vec!["assemble", "f", "-o", "g.gif"],
    ];
    render_ok(
        &stratus(),
        &d.join("f"),
        "16x8",
        "1000",
        &["--frames", "0..2"],
    );
    std::fs::create_dir(d.join("g.gif")).unwrap();
    for args in cases {
        let r = run_limited(d, &args, Duration::from_secs(30));
        assert_eq!(code(&r), 2, "{args:?}: {}", stderr(&r));
        assert!(
            stderr(&r).contains("is a directory") || stderr(&r).contains("would overwrite"),
            "{args:?}: {}",
            stderr(&r)
        );
    }
}

fn lit(path: &Path) -> usize {
    let (_, _, _, px) = decode_png(path);
    px.iter().filter(|&&v| v > 40).count()
}

// Item 16: numeric extremes are refused clearly or rendered as if scaled.
#[test]
fn numeric_extremes_give_a_clear_error_or_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let curve = |p: f64| {
        format!(
            "(name: \"a\", keyframes: [(time: 0, p0: ({}, 0), p1: (0, {}), p2: ({}, 0))]),",
            -4.0 * p,
            2.0 * p,
            4.0 * p
        )
    };
    write(d, "huge.ron", &ron_scene("", &curve(1e154)));
    let r = run(&["check", s(&d.join("huge.ron"))]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("at most"), "{}", stderr(&r));
    let subnormal = r#"(name: "a", keyframes: [(time: 0, p0: (-4, 0), p1: (0, 2), p2: (4, 0)), (time: 1e-310, p1: (0, 3), ease: "smooth")]),"#;
    write(d, "sub.ron", &ron_scene("", subnormal));
    let r = run(&["check", s(&d.join("sub.ron"))]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("apart") && !stderr(&r).contains("NaN"),
        "{}",
        stderr(&r)
    );
    let weight = r#"(name: "a", weight: 5e-324, keyframes: [(time: 0, p0: (-4, 0), p1: (0, 2), p2: (4, 0))]),"#;
    write(d, "w.ron", &ron_scene("", weight));
    let r = run(&["check", s(&d.join("w.ron"))]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("weight"), "{}", stderr(&r));
    // A cloud 1e-11 wide fills the automatic view like one 1 wide.
    write(d, "tiny.ron", &ron_scene("", &curve(1e-11)));
    write(d, "unit.ron", &ron_scene("", &curve(1.0)));
    for f in ["tiny.ron", "unit.ron"] {
        render_ok(&d.join(f), &d.join("c"), "64x32", "20000", &[]);
    }
    let (tiny, unit) = (
        lit(&d.join("c/tiny_00000.png")),
        lit(&d.join("c/unit_00000.png")),
    );
    assert!(
        unit > 50 && tiny * 2 > unit,
        "lit pixels: tiny {tiny}, unit {unit}"
    );
    // A mesh at scale 1e20 renders like the same mesh at scale 1.
    let tet = |k: f64| {
        format!("v 0 0 0\nv {k} 0 0\nv 0 {k} 0\nv 0 0 {k}\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    };
    write(d, "big.obj", &tet(1e20));
    write(d, "one.obj", &tet(1.0));
    for m in ["big", "one"] {
        let r = run(&[
            "view",
            s(&d.join(format!("{m}.obj"))),
            "-o",
            s(&d.join(format!("{m}.png"))),
        ]);
        assert_eq!(code(&r), 0, "{}", stderr(&r));
    }
    assert_eq!(
        decode_png(&d.join("big.png")).3,
        decode_png(&d.join("one.png")).3
    );
}

// Item 17: an error on a 1 MB line echoes a window of it, not the line.
#[test]
fn an_error_on_a_huge_line_prints_a_bounded_snippet() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("Scene(curves: [], {}oops: 1)", " ".repeat(1 << 20));
    let scene = write(dir.path(), "long.ron", &text);
    let r = run(&["check", s(&scene)]);
    assert_eq!(code(&r), 2);
    assert!(r.stderr.len() < 4096, "{} bytes of stderr", r.stderr.len());
    assert!(stderr(&r).contains("long.ron:1:"), "{}", stderr(&r));
}

// Item 18: a UTF-8 byte-order mark in RON (and TOML) is accepted.
#[test]
fn a_byte_order_mark_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["stratus.ron", "lenticular.toml"] {
        let mut bytes = b"\xef\xbb\xbf".to_vec();
        bytes.extend(std::fs::read(root().join("scenes").join(name)).unwrap());
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let r = run(&["check", s(&p)]);
        assert_eq!(code(&r), 0, "{name}: {}", stderr(&r));
    }
}

// Item 19: TOML pairs with extra elements are refused, pointing at them.
#[test]
fn toml_pairs_with_extra_elements_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let original = std::fs::read_to_string(root().join("scenes/lenticular.toml")).unwrap();
    for (from, to) in [
        ("size = [1000, 300]", "size = [64, 64, 99]"),
        ("centre = [0.0, 0.3]", "centre = [0.0, 0.3, 7.0]"),
    ] {
        assert!(original.contains(from));
        let p = write(dir.path(), "x.toml", &original.replace(from, to));
        let r = run(&["check", s(&p)]);
        assert_eq!(code(&r), 2, "{to}: {}", stderr(&r));
        assert!(
            stderr(&r).contains("expected 2 values, got 3"),
            "{}",
            stderr(&r)
        );
        assert!(stderr(&r).contains("x.toml:"), "{}", stderr(&r));
    }
}

// Item 20: flags get the checks the scene's values get.
#[test]
fn flags_are_validated_like_scene_values() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, value, needle) in [
        ("--iterations", "0", "at least 1"),
        ("--size", "100000x1", "16384"),
    ] {
        let args = ["render", STRATUS, "-o", "o", "--frame", "0", flag, value];
        let r = run_limited(dir.path(), &args, Duration::from_secs(20));
        assert_eq!(code(&r), 2, "{flag} {value}: {}", stderr(&r));
        assert!(stderr(&r).contains(needle), "{}", stderr(&r));
    }
    assert!(entries(&dir.path().join("o")).is_empty());
}

// Item 21: `check` finds a job's k past the mesh's faces (with file:line) and shows u-clamp
// warnings like `render`.
#[test]
fn check_validates_jobs_against_their_mesh_and_shows_clamp_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let jobs =
        "    jobs: [(mesh: \"synthetic:molar\", method: \"top-down\",\n        k: 1000000)],";
    let scene = write(
        dir.path(),
        "j.ron",
        &ron_scene(
            jobs,
            r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#,
        ),
    );
    let r = run(&["check", s(&scene)]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("j.ron:5:9") && stderr(&r).contains("exceeds"),
        "{}",
        stderr(&r)
    );
    let r = run(&[
        "render",
        s(&scene),
        "-o",
        s(&dir.path().join("o")),
        "--iterations",
        "1000",
    ]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        entries(&dir.path().join("o")).is_empty(),
        "render wrote frames before failing"
    );
    let clamp = r#"(name: "a", keyframes: [(time: 0, p0: (-4, 0), p1: (0, 2), p2: (4, 0), u: 0.5), (time: 1, u: 0.999, ease: "smooth"), (time: 1.01, u: 0.001, ease: "smooth")]),
        (name: "b", keyframes: [(time: 0, p0: (-4, -1), p1: (0, -3), p2: (4, -1))]),"#;
    let scene = write(
        dir.path(),
        "u.ron",
        &ron_scene("    timeline: (fps: 24, duration: 1.5),", clamp),
    );
    let r = run(&["check", s(&scene)]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let all = format!("{}{}", String::from_utf8_lossy(&r.stdout), stderr(&r));
    assert!(all.contains("clamped"), "{all}");
}

// Item 22: the messages name the real problem.
#[test]
fn messages_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "zero.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 0 1 2\n",
    );
    let r = run(&["info", s(&d.join("zero.obj"))]);
    assert_eq!(code(&r), 2);
    assert!(stderr(&r).contains("1-based"), "{}", stderr(&r));
    write(d, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write(d, "empty.seg", "");
    let view_with = |labels: &str| {
        run(&[
            "view",
            s(&d.join("t.obj")),
            "--labels",
            s(&d.join(labels)),
            "-o",
            s(&d.join("v.png")),
        ])
    };
    let r = view_with("empty.seg");
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("label file is empty") && !stderr(&r).contains("mesh is empty"),
        "{}",
        stderr(&r)
    );
    std::fs::create_dir(d.join("dir.seg")).unwrap();
    let r = view_with("dir.seg");
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("dir.seg") && !stderr(&r).contains("cannot read mesh"),
        "{}",
        stderr(&r)
    );
    std::fs::create_dir(d.join("adir.ply")).unwrap();
    let jobs = "    jobs: [(mesh: \"adir.ply\", method: \"bottom-up\")],";
    let scene = write(
        d,
        "j.ron",
        &ron_scene(
            jobs,
            r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#,
        ),
    );
    let r = run(&["check", s(&scene)]);
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("is a directory") && !stderr(&r).contains("not found"),
        "{}",
        stderr(&r)
    );
}

/// Picks from lists with the tests' seeded generator.
trait Pick {
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str;
}

impl Pick for Gen {
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[(self.next() % xs.len() as u64) as usize]
    }
}

/// The inputs of the issue's classes, written into `d`: (scenes, meshes, label files).
fn hostile_inputs(d: &Path) -> (Vec<&'static str>, Vec<&'static str>, Vec<&'static str>) {
    let small = ron_scene("    timeline: (fps: 4, duration: 1),", CURVE_A);
    write(d, "ok.ron", &small);
    let mut bom = b"\xef\xbb\xbf".to_vec();
    bom.extend_from_slice(small.as_bytes());
    std::fs::write(d.join("bom.ron"), bom).unwrap();
    write(d, "chain.ron", &chain_scene(2000));
    write(
        d,
        "long.ron",
        &format!("Scene(curves: [], {}oops: 1)", " ".repeat(1 << 18)),
    );
    let big =
        r#"(name: "a", keyframes: [(time: 0, p0: (-4e154, 0), p1: (0, 2e154), p2: (4e154, 0))]),"#;
    write(d, "huge.ron", &ron_scene("", big));
    let weight = CURVE_A.replace("(name: \"a\",", "(name: \"a\", weight: 5e-324,");
    write(d, "weight.ron", &ron_scene("", &weight));
    let toml = std::fs::read_to_string(root().join("scenes/lenticular.toml"))
        .unwrap()
        .replace("size = [1000, 300]", "size = [64, 64, 99]");
    write(d, "extra.toml", &toml);
    std::fs::create_dir_all(d.join("dir.ron")).unwrap();
    // Issue 24: a filter radius past its cap, and a mesh of zeros with each format's name.
    let filter = small.replace(
        "render: (",
        "render: (density_filter: (max_radius: 1e308), ",
    );
    write(d, "filter.ron", &filter);
    for ext in ["off", "stl"] {
        let f = std::fs::File::create(d.join(format!("zeros.{ext}"))).unwrap();
        f.set_len(256 << 20).unwrap();
    }
    write(d, "fan.obj", &fan_obj(2000));
    write(d, "grid.obj", &grid_obj(20));
    write(d, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    write(
        d,
        "grid.seg",
        &(0..800).map(|f| format!("{}\n", f % 3)).collect::<String>(),
    );
    write(d, "empty.seg", "");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", d.join("zero.ply")).unwrap();
        let _ = Command::new("mkfifo").arg(d.join("fifo.ron")).status();
    }
    (
        vec![
            "ok.ron",
            "bom.ron",
            "chain.ron",
            "long.ron",
            "huge.ron",
            "weight.ron",
            "extra.toml",
            "dir.ron",
            "fifo.ron",
            "missing.ron",
            "filter.ron",
        ],
        vec![
            "fan.obj",
            "grid.obj",
            "zero.obj",
            "zero.ply",
            "synthetic:molar",
            "dir.ron",
            "zeros.off",
            "zeros.stl",
        ],
        vec!["grid.seg", "empty.seg", "zero.ply", "dir.ron"],
    )
}

const CURVE_A: &str = r#"(name: "a", keyframes: [(time: 0, p0: (-4, 0), p1: (0, 2), p2: (4, 0)), (time: 1, p1: (0, 3))]),"#;

/// What `keep` holds: each file with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    entries(dir)
        .into_iter()
        .filter(|n| !n.starts_with(".nimbus-"))
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap_or_default();
            (n, bytes)
        })
        .collect()
}

/// One random command line over the hostile inputs, writing into `keep` now and then.
fn random_command(g: &mut Gen, scenes: &[&str], meshes: &[&str], labels: &[&str]) -> Vec<String> {
    let sizes = ["16x8", "1x1", "1x9", "100000x1", "0x4", "33x17"];
    let points = ["1000", "0", "2e4", "lots", "1e30"];
    let args: Vec<&str> = match g.next() % 12 {
        0 | 1 => {
            let mut a = vec![
                "render",
                g.pick(scenes),
                "-o",
                g.pick(&["keep", "out", "ok.ron"]),
            ];
            a.extend(["--size", g.pick(&sizes), "--iterations", g.pick(&points)]);
            a.extend(match g.next() % 6 {
                0 => vec!["--gif"],
                1 => vec!["--storyboard", g.pick(&["2", "100000", "0"])],
                2 => vec!["--resume", "--frames", "0..3"],
                3 => vec!["--threads", g.pick(&["1", "100000", "0"])],
                4 => vec!["--shard", g.pick(&["1/2", "2/2", "4/3"])],
                _ => vec!["--max-disk", g.pick(&["1K", "1G"]), "--gif"],
            });
            a
        }
        2 => vec!["check", g.pick(scenes)],
        3 => vec!["info", g.pick(meshes)],
        4 => {
            let mut a = vec!["segment", g.pick(meshes), "-o", "seg"];
            a.extend(match g.next() % 3 {
                0 => vec![
                    "--method",
                    "watershed",
                    "--smoothing",
                    g.pick(&["3", "1000000000"]),
                ],
                1 => vec!["--method", "bottom-up"],
                _ => vec![
                    "--method",
                    "top-down",
                    "--k",
                    g.pick(&["3", "0", "99999999"]),
                ],
            });
            a
        }
        5 => vec![
            "view",
            g.pick(meshes),
            "--labels",
            g.pick(labels),
            "-o",
            g.pick(&["v.png", "dir.ron", "keep/keep_00000.png"]),
        ],
        6 => vec![
            "assemble",
            "keep",
            "-o",
            g.pick(&["a.gif", "keep/keep_00000.png", "dir.ron", "keep/keep.gif"]),
        ],
        7 => vec!["eval", g.pick(meshes), g.pick(labels), g.pick(labels)],
        // Issue 24's flags: counts, budgets and the flags beside --points-ply.
        8 => {
            let mut a = vec!["render", g.pick(scenes), "--points-ply", "p.ply"];
            a.push(g.pick(&["100", "18446744073709551615", "1e9", "2e3", "-1"]));
            a.extend(match g.next() % 5 {
                0 => vec!["--time", g.pick(&["99", "0", "NaN"])],
                1 => vec!["--frame", "0", "--video", "v.mp4"],
                2 => vec!["--frame", "0", "--shard", "1/2"],
                3 => vec!["--frame", "0", "--max-disk", "1K"],
                _ => vec!["--frame", "0"],
            });
            a
        }
        9 => {
            let mut a = vec!["view", g.pick(meshes), "-o", "v.png"];
            a.extend(match g.next() % 3 {
                0 => vec!["--supersample", g.pick(&["0", "4294967295", "3"])],
                1 => vec![
                    "--views",
                    g.pick(&[
                        "top,iso",
                        "1e308:89",
                        "top,top,top,top,top,top,top,top,top,top,top,top",
                    ]),
                ],
                _ => vec![
                    "--turntable",
                    g.pick(&["0", "4294967295", "3"]),
                    "-o",
                    "t.gif",
                ],
            });
            a
        }
        10 => {
            let mut a = vec!["measure", g.pick(meshes)];
            a.extend(match g.next() % 4 {
                0 => vec!["--steps", g.pick(&["4294967295", "361", "0", "2"])],
                1 => vec!["--rotation", g.pick(&["1e308", "-361", "45"])],
                2 => vec!["--step-size", g.pick(&["1e308", "0", "5"])],
                _ => vec!["--csv", g.pick(&["-", "m.csv", "dir.ron"])],
            });
            a
        }
        _ => match g.next() % 2 {
            0 => vec![
                "assemble",
                "keep",
                "-o",
                "f.gif",
                "--fps",
                g.pick(&["1000", "0.001", "NaN", "12"]),
            ],
            _ => vec![
                "check",
                g.pick(scenes),
                "--max-memory",
                g.pick(&["1K", "1T", "0"]),
            ],
        },
    };
    args.into_iter().map(String::from).collect()
}

// The bounded property test of issue 12: random commands and flags over hostile inputs, some
// interrupted by a signal. None may panic (101) or abort (134), run past its bound, leave a
// temporary file, or lose an output a previous run wrote.
#[test]
fn reliability_property() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (scenes, meshes, labels) = hostile_inputs(d);
    std::fs::copy(d.join("ok.ron"), d.join("keep.ron")).unwrap();
    let r = run_limited(
        d,
        &[
            "render",
            "keep.ron",
            "-o",
            "keep",
            "--size",
            "16x8",
            "--iterations",
            "2000",
            "--gif",
        ],
        Duration::from_secs(20),
    );
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let mut before = snapshot(&d.join("keep"));
    let mut g = Gen(12);
    for _ in 0..60 {
        let args = random_command(&mut g, &scenes, &meshes, &labels);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let signal = match g.next() % 5 {
            0 => Some(g.pick(&["INT", "TERM", "HUP"])),
            _ => None,
        };
        let status = match signal {
            Some(sig) => {
                let after = Duration::from_millis(g.next() % 300);
                let (_, c, took) = signal_after(d, &args, sig, after);
                assert!(
                    took < Duration::from_secs(3),
                    "{args:?} after SIG{sig}: {took:?}"
                );
                c
            }
            None => {
                let r = run_limited(d, &args, Duration::from_secs(10));
                assert!(!stderr(&r).contains("panicked"), "{args:?}: {}", stderr(&r));
                code(&r)
            }
        };
        assert!(
            ![101, 134, -1].contains(&status),
            "{args:?} {signal:?}: exit {status}"
        );
        for sub in ["", "keep", "out", "seg"] {
            assert!(
                temp_files(&d.join(sub)).is_empty(),
                "{args:?} left {:?}",
                temp_files(&d.join(sub))
            );
        }
        let after = snapshot(&d.join("keep"));
        if status == 0 {
            before = after;
            continue;
        }
        // A failed or interrupted run loses nothing: every earlier file is there; aggregates
        // (the GIF, the manifest) are unchanged; frames are whole PNGs.
        for (name, bytes) in &before {
            let now = after.iter().find(|(n, _)| n == name);
            assert!(now.is_some(), "{args:?} {signal:?} removed keep/{name}");
            let now = &now.unwrap().1;
            if name.ends_with(".png") {
                assert!(
                    image::load_from_memory(now).is_ok(),
                    "{args:?} broke keep/{name}"
                );
            } else {
                assert_eq!(now, bytes, "{args:?} {signal:?} changed keep/{name}");
            }
        }
        before = after;
    }
}

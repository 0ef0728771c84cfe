//! `nimbus watch` against real file-system events: in-place saves, rename-over saves, delete and
//! recreate, broken then fixed scenes, bursts of saves, and no render loop when the output
//! directory sits inside the watched one. Every wait is bounded.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::util::*;

/// A running `nimbus watch` with its stdout and stderr collected line by line.
pub(crate) struct Watch {
    child: Child,
    lines: Arc<Mutex<Vec<String>>>,
    out: PathBuf,
}

impl Watch {
    pub(crate) fn start(scene: &Path, out: &Path, extra: &[&str]) -> Watch {
        Watch::start_env(scene, out, extra, &[])
    }

    /// As [`Watch::start`], with these environment variables set.
    pub(crate) fn start_env(
        scene: &Path,
        out: &Path,
        extra: &[&str],
        env: &[(&str, &Path)],
    ) -> Watch {
        let mut cmd = nimbus();
        cmd.envs(env.iter().copied());
        cmd.args([
            "watch",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args(extra);
        let mut child = cmd
            .stderr(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("start nimbus watch");
        let lines = Arc::new(Mutex::new(Vec::new()));
        let stderr = child.stderr.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let readers: [Box<dyn std::io::Read + Send>; 2] = [Box::new(stderr), Box::new(stdout)];
        for pipe in readers {
            let sink = lines.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    sink.lock().unwrap().push(line);
                }
            });
        }
        Watch {
            child,
            lines,
            out: out.to_path_buf(),
        }
    }

    /// Status lines that report a finished preview.
    fn renders(&self) -> usize {
        self.lines
            .lock()
            .unwrap()
            .iter()
            .filter(|l| l.contains("preview of frame"))
            .count()
    }

    pub(crate) fn log(&self) -> String {
        self.lines.lock().unwrap().join("\n")
    }

    /// Waits (at most 10 s) until `cond` holds; panics with the log otherwise.
    pub(crate) fn wait(&self, what: &str, cond: impl Fn(&Watch) -> bool) {
        let start = Instant::now();
        while !cond(self) {
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "timed out waiting for {what}; log:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn preview(&self) -> Option<Vec<u8>> {
        let p = self.out.join("preview.png");
        image::open(&p).ok().map(|i| i.into_bytes())
    }

    pub(crate) fn alive(&mut self) -> bool {
        self.child.try_wait().unwrap().is_none()
    }

    /// Ctrl-C: the watch must end with exit code 0.
    pub(crate) fn interrupt(mut self) -> String {
        let pid = self.child.id().to_string();
        let ok = std::process::Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success();
        assert!(ok);
        let start = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "watch did not stop on Ctrl-C"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        assert_eq!(status.code(), Some(0), "log:\n{}", self.log());
        self.log()
    }
}

/// A test that fails half-way must not leave its watch running.
impl Drop for Watch {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

pub(crate) fn scene_text(seed: u32, points: u32) -> String {
    format!(
        "Scene(\n    canvas: (size: (64, 32), supersample: 1),\n    render: (points: {points}, seed: {seed}),\n    curves: [\n        (name: \"a\", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),\n        (name: \"b\", keyframes: [(time: 0, p0: (0, 0), p1: (1, -1), p2: (2, 0.5))]),\n    ],\n)\n"
    )
}

/// Saves like vim or VS Code: a temporary file renamed over the scene.
pub(crate) fn save_by_rename(path: &Path, text: &str) {
    let tmp = path.with_file_name(".scene.ron.swp");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

pub(crate) fn no_temp_files(dir: &Path) {
    for f in entries(dir) {
        assert!(
            !f.starts_with(".nimbus-"),
            "temporary file {f} left in {}",
            dir.display()
        );
    }
}

#[test]
fn every_kind_of_save_rerenders_and_errors_do_not_stop_the_watch() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.ron", &scene_text(1, 20_000));
    // The output directory inside the watched directory must not cause a render loop.
    let mut w = Watch::start(&scene, &dir.path().join("out"), &[]);
    w.wait("the first preview", |w| {
        w.renders() >= 1 && w.preview().is_some()
    });
    let mut last = w.preview().unwrap();
    let expect_change = |w: &Watch, what: &str, n: usize, last: &mut Vec<u8>| {
        w.wait(what, |w| {
            w.renders() >= n && w.preview().is_some_and(|p| p != *last)
        });
        *last = w.preview().unwrap();
    };

    // In place.
    std::fs::write(&scene, scene_text(2, 20_000)).unwrap();
    expect_change(&w, "an in-place save", 2, &mut last);
    // Rename over, several times in a row.
    for (k, seed) in [3, 4, 5].into_iter().enumerate() {
        save_by_rename(&scene, &scene_text(seed, 20_000));
        expect_change(&w, "a rename-over save", 3 + k, &mut last);
    }
    // Delete, then recreate.
    std::fs::remove_file(&scene).unwrap();
    w.wait("the missing-file status", |w| {
        w.log().contains("waiting for it to reappear")
    });
    assert!(w.alive());
    std::fs::write(&scene, scene_text(6, 20_000)).unwrap();
    expect_change(&w, "the recreated scene", 6, &mut last);
    // A broken save: a diagnostic, the watch lives on, the preview stays.
    std::fs::write(
        &scene,
        scene_text(7, 20_000).replace("p1: (1, 2)", "p1: (1, 2) oops"),
    )
    .unwrap();
    w.wait("the diagnostic", |w| w.log().contains("scene has errors"));
    assert!(w.log().contains("scene.ron:"), "{}", w.log());
    assert!(w.alive());
    assert_eq!(
        w.preview().unwrap(),
        last,
        "a broken save replaced the preview"
    );
    // Fixed again.
    std::fs::write(&scene, scene_text(8, 20_000)).unwrap();
    expect_change(&w, "the fixed scene", 7, &mut last);
    // Idle: no render loop from the outputs written inside the watched directory.
    let settled = w.renders();
    std::thread::sleep(Duration::from_millis(700));
    assert_eq!(
        w.renders(),
        settled,
        "renders went on without saves:\n{}",
        w.log()
    );
    w.interrupt();
    no_temp_files(dir.path());
    no_temp_files(&dir.path().join("out"));
}

#[test]
fn a_burst_of_saves_ends_on_the_last_state_and_matches_render() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "burst.ron", &scene_text(1, 300_000));
    let out = dir.path().join("out");
    let w = Watch::start(&scene, &out, &["--threads", "2"]);
    w.wait("the first preview", |w| w.log().contains("refined"));
    for seed in [11, 12, 13] {
        save_by_rename(&scene, &scene_text(seed, 300_000));
        std::thread::sleep(Duration::from_millis(5));
    }
    // What `nimbus render --time` gives for the third save, with the same flags.
    let expected_dir = tempfile::tempdir().unwrap();
    let third = write(expected_dir.path(), "burst.ron", &scene_text(13, 300_000));
    let r = run(&[
        "render",
        third.to_str().unwrap(),
        "-o",
        expected_dir.path().to_str().unwrap(),
        "--time",
        "0",
        "--threads",
        "1",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let expected = decode_png(&expected_dir.path().join("burst_00000.png")).3;
    w.wait("the refined preview of the third save", |w| {
        w.preview().is_some_and(|p| p == expected)
    });
    w.interrupt();
    no_temp_files(&out);
}

/// Resident memory of a process in KiB, from /proc.
fn rss_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

#[test]
fn soak_of_200_random_valid_and_invalid_saves() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "soak.ron", &scene_text(1, 20_000));
    let out = dir.path().join("out");
    let mut w = Watch::start(&scene, &out, &[]);
    w.wait("the first preview", |w| w.renders() >= 1);
    let pid = w.child.id();
    let mut state = 0x5eed_u64;
    let mut last_valid = 1u32;
    let mut rss_early = None;
    for i in 0..200u32 {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let seed = 100 + i;
        let text = match (state >> 33) % 4 {
            // Broken syntax, a value out of range, an unknown field: the watch must survive.
            0 => scene_text(seed, 20_000).replace("keyframes", "keyfra mes"),
            1 => scene_text(seed, 20_000).replace("p1: (1, 2)", "p1: (1, 2), u: 7"),
            _ => {
                last_valid = seed;
                scene_text(seed, 20_000)
            }
        };
        if (state >> 40) % 2 == 0 {
            save_by_rename(&scene, &text);
        } else {
            std::fs::write(&scene, &text).unwrap();
        }
        std::thread::sleep(Duration::from_millis(120));
        assert!(w.alive(), "the watch died at save {i}:\n{}", w.log());
        if i == 50 {
            rss_early = rss_kib(pid);
        }
    }
    // The final preview is the last valid scene.
    let expected_dir = tempfile::tempdir().unwrap();
    let last = write(
        expected_dir.path(),
        "soak.ron",
        &scene_text(last_valid, 20_000),
    );
    let r = run(&[
        "render",
        last.to_str().unwrap(),
        "-o",
        expected_dir.path().to_str().unwrap(),
        "--time",
        "0",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let expected = decode_png(&expected_dir.path().join("soak_00000.png")).3;
    w.wait("the preview of the last valid save", |w| {
        w.preview().is_some_and(|p| p == expected)
    });
    // Memory stays flat: no growth with the number of saves beyond a small allowance.
    if let (Some(early), Some(late)) = (rss_early, rss_kib(pid)) {
        assert!(
            late < early + 16 * 1024,
            "resident memory grew from {early} KiB to {late} KiB"
        );
    }
    w.interrupt();
    no_temp_files(&out);
}

#[test]
fn a_mesh_named_by_a_job_is_watched_and_jobs_rerun_only_when_their_inputs_change() {
    let dir = tempfile::tempdir().unwrap();
    let cube = "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
    let mesh = write(dir.path(), "cube.off", cube);
    let job = "\n    jobs: [(mesh: \"cube.off\", method: \"bottom-up\", threshold: 0.01)],";
    let text = |seed: u32| {
        scene_text(seed, 20_000).replace("\n    curves:", &format!("{job}\n    curves:"))
    };
    let scene = write(dir.path(), "jobs.ron", &text(1));
    let w = Watch::start(&scene, &dir.path().join("out"), &[]);
    w.wait("the first run of the job", |w| {
        w.log().contains("1 job re-run")
    });
    // A scene edit that leaves the job alone does not re-run it.
    save_by_rename(&scene, &text(2));
    w.wait("the unchanged job", |w| {
        w.log().contains("0 jobs re-run, 1 unchanged")
    });
    // Editing the mesh (in another file than the scene) re-runs it.
    let before = w.log().matches("1 job re-run").count();
    std::fs::write(&mesh, cube.replace("1 1 1\n", "1 1 1.5\n")).unwrap();
    w.wait("the job after the mesh changed", |w| {
        w.log().matches("1 job re-run").count() > before
    });
    assert!(w.log().contains("cube.off changed"), "{}", w.log());
    w.interrupt();
}

#[test]
fn measure_jobs_rerun_when_their_mesh_changes() {
    let dir = tempfile::tempdir().unwrap();
    let cube = "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
    let mesh = write(dir.path(), "cube.off", cube);
    let job = "\n    jobs: [(mesh: \"cube.off\", measure: [\"dne\", \"slope\"])],";
    let text = |seed: u32| {
        scene_text(seed, 20_000).replace("\n    curves:", &format!("{job}\n    curves:"))
    };
    let scene = write(dir.path(), "measure.ron", &text(1));
    let out = dir.path().join("out");
    let w = Watch::start(&scene, &out, &[]);
    let json = out.join("cube.measure.json");
    w.wait("the first run of the measure job", |w| {
        w.log().contains("1 job re-run") && json.is_file()
    });
    let first = std::fs::read_to_string(&json).unwrap();
    assert!(first.contains("\"slope\""), "{first}");
    save_by_rename(&scene, &text(2));
    w.wait("the unchanged job", |w| {
        w.log().contains("0 jobs re-run, 1 unchanged")
    });
    std::fs::write(&mesh, cube.replace("1 1 1\n", "1 1 1.5\n")).unwrap();
    w.wait("the measures of the changed mesh", |_| {
        std::fs::read_to_string(&json).is_ok_and(|t| t != first)
    });
    w.interrupt();
}

#[test]
fn the_polling_watcher_sees_saves_too() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "poll.ron", &scene_text(1, 20_000));
    let w = Watch::start(&scene, &dir.path().join("out"), &["--poll"]);
    w.wait("the first preview", |w| {
        w.renders() >= 1 && w.preview().is_some()
    });
    let first = w.preview().unwrap();
    save_by_rename(&scene, &scene_text(2, 20_000));
    w.wait("a polled rename-over save", |w| {
        w.renders() >= 2 && w.preview().is_some_and(|p| p != first)
    });
    let second = w.preview().unwrap();
    std::fs::write(&scene, scene_text(3, 20_000)).unwrap();
    w.wait("a polled in-place save", |w| {
        w.renders() >= 3 && w.preview().is_some_and(|p| p != second)
    });
    w.interrupt();
}

// Issue 12 item 8: a scene that is briefly a FIFO is refused (without blocking the watch), and
// the watch renders again once it is a file.
#[cfg(unix)]
#[test]
fn a_scene_that_is_briefly_a_fifo_does_not_stop_the_watch() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.ron", &scene_text(1, 20_000));
    let mut w = Watch::start(&scene, &dir.path().join("out"), &[]);
    w.wait("the first preview", |w| w.renders() >= 1);
    std::fs::remove_file(&scene).unwrap();
    let made = std::process::Command::new("mkfifo")
        .arg(&scene)
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    w.wait("the refusal", |w| w.log().contains("not a regular file"));
    assert!(w.alive());
    save_by_rename(&scene, &scene_text(2, 20_000));
    w.wait("a preview after the FIFO", |w| w.renders() >= 2);
    w.interrupt();
}

#[test]
fn ctrl_c_in_the_first_render_says_it_stopped_not_that_it_was_superseded() {
    let dir = tempfile::tempdir().unwrap();
    // Long enough that the signal lands inside the first render.
    let scene = write(dir.path(), "scene.ron", &scene_text(1, 400_000_000));
    let w = Watch::start(&scene, &dir.path().join("out"), &[]);
    w.wait("the watch to start", |w| w.log().contains("watching"));
    std::thread::sleep(Duration::from_millis(300));
    let log = w.interrupt();
    assert!(log.contains("start: render stopped"), "{log}");
    assert!(!log.contains("superseded"), "{log}");
}

#[test]
fn the_debounce_is_capped_at_ten_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "scene.ron", &scene_text(1, 20_000));
    let out = dir.path().join("out");
    for ms in ["18446744073709551615", "10001"] {
        let r = run(&[
            "watch",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--debounce-ms",
            ms,
        ]);
        assert_eq!(r.status.code(), Some(2), "{ms}: {}", stderr(&r));
        assert!(stderr(&r).contains("0..=10000"), "{ms}: {}", stderr(&r));
    }
    // The cap itself is a debounce like any other.
    let mut w = Watch::start(&scene, &out, &["--debounce-ms", "10000"]);
    w.wait("the first preview", |w| w.renders() >= 1);
    assert!(w.alive());
    w.interrupt();
}

//! `render --video`: frames piped into ffmpeg; the file decodes to the scene's frame count.
//! Needs ffmpeg and ffprobe: skipped with a message when they are missing, required in CI.

use std::process::Command;

use crate::util::*;

/// Whether ffmpeg and ffprobe run; panics in CI (CI=true) when they do not.
fn have_ffmpeg() -> bool {
    let runs = |p: &str| {
        Command::new(p)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let ok = runs("ffmpeg") && runs("ffprobe");
    if !ok {
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "ffmpeg/ffprobe are missing in CI: .ci/run installs the Debian package ffmpeg"
        );
        eprintln!("SKIPPED: ffmpeg or ffprobe is not on PATH (apt-get install ffmpeg)");
    }
    ok
}

/// The number of decoded video frames, counted by ffprobe.
fn probe_frames(path: &std::path::Path) -> u64 {
    let o = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,pix_fmt",
            "-of",
            "default=nw=1",
        ])
        .arg(path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("pix_fmt=yuv420p"), "{text}");
    text.lines()
        .find_map(|l| l.strip_prefix("nb_read_frames="))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("ffprobe: {text} {}", String::from_utf8_lossy(&o.stderr)))
}

/// A 9-frame animation on an odd-sized canvas (yuv420p needs even sides: nimbus pads).
fn nine_frames(dir: &std::path::Path) -> std::path::PathBuf {
    let curve = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0)),
        (time: 1, p0: (0, 0), p1: (1, 1), p2: (2, 0))]),"#;
    write(
        dir,
        "nine.ron",
        &ron_scene("    timeline: (fps: 8),", curve),
    )
}

#[test]
fn render_video_decodes_to_the_scene_frame_count() {
    if !have_ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = nine_frames(dir.path());
    for name in ["nine.mp4", "nine.webm"] {
        let video = dir.path().join(name);
        let out = dir.path().join("o");
        render_ok(
            &scene,
            &out,
            "33x17",
            "2e3",
            &["--video", video.to_str().unwrap()],
        );
        assert_eq!(probe_frames(&video), 9, "{name}");
        assert!(
            entries(dir.path())
                .iter()
                .all(|f| !f.starts_with(".nimbus-"))
        );
    }
}

#[test]
fn render_video_without_ffmpeg_names_the_program_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = nine_frames(dir.path());
    let video = dir.path().join("v.mp4");
    let out = dir.path().join("o");
    let empty = dir.path().join("empty-path");
    std::fs::create_dir(&empty).unwrap();
    let o = nimbus()
        .env("PATH", &empty)
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args(["--video", video.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`ffmpeg` on PATH"), "{}", stderr(&o));
    assert!(
        !video.exists() && !out.exists(),
        "nothing rendered before the check"
    );
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--video",
        "v.avi",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".mp4 or .webm"), "{}", stderr(&o));
}

/// The decoded frames' MD5s (ffmpeg's framemd5 muxer): what a player shows, frame by frame.
fn decoded_frames(path: &std::path::Path) -> Vec<String> {
    let o = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(path)
        .args(["-f", "framemd5", "-"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.rsplit(',').next().map(|h| h.trim().to_string()))
        .collect()
}

/// Issue 24 item 25: `--video --no-png` pipes the frames from memory: the video shows what the
/// PNG frames' video shows, and no PNG, manifest record or staging file is left behind.
#[test]
fn render_video_without_png_frames_leaves_only_the_video() {
    if !have_ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = nine_frames(dir.path());
    let with_png = dir.path().join("with.mp4");
    render_ok(
        &scene,
        &dir.path().join("frames"),
        "33x17",
        "2e3",
        &["--video", with_png.to_str().unwrap()],
    );
    let out = dir.path().join("o");
    let video = dir.path().join("nine.mp4");
    render_ok(
        &scene,
        &out,
        "33x17",
        "2e3",
        &["--video", video.to_str().unwrap(), "--no-png", "--gif"],
    );
    assert_eq!(probe_frames(&video), 9);
    let expected = decoded_frames(&with_png);
    assert_eq!(expected.len(), 9);
    assert_eq!(
        decoded_frames(&video),
        expected,
        "not the PNG frames' video"
    );
    // The GIF beside it, and nothing else: no frame, no manifest claiming frames.
    assert_eq!(entries(&out), vec!["nine.gif"]);
    assert!(
        entries(dir.path())
            .iter()
            .all(|f| !f.starts_with(".nimbus-")),
        "{:?}",
        entries(dir.path())
    );
    // The video alone.
    let alone = dir.path().join("alone");
    let webm = dir.path().join("nine.webm");
    render_ok(
        &scene,
        &alone,
        "33x17",
        "2e3",
        &["--video", webm.to_str().unwrap(), "--no-png"],
    );
    assert_eq!(probe_frames(&webm), 9);
    assert!(entries(&alone).is_empty(), "{:?}", entries(&alone));
}

/// `--no-png` with nothing else to write, and with `--resume` (which has no PNG files to skip),
/// is refused before anything is rendered, exit 2.
#[test]
fn no_png_without_a_sequence_or_with_resume_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scene = nine_frames(dir.path());
    let out = dir.path().join("o");
    let video = dir.path().join("v.mp4");
    let (s, o, v) = (
        scene.to_str().unwrap(),
        out.to_str().unwrap(),
        video.to_str().unwrap(),
    );
    let r = run(&["render", s, "-o", o, "--no-png"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("--gif"), "{}", stderr(&r));
    if have_ffmpeg() {
        let r = run(&["render", s, "-o", o, "--no-png", "--video", v, "--resume"]);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(
            stderr(&r).contains("--resume") && stderr(&r).contains("--no-png writes none"),
            "{}",
            stderr(&r)
        );
    }
    assert!(
        !out.exists() && !video.exists(),
        "{:?}",
        entries(dir.path())
    );
}

/// A `--video --no-png` render stopped by Ctrl-C (or failing) leaves the earlier video as it
/// was and no temporary file, and ffmpeg does not outlive it.
#[test]
fn an_interrupted_video_without_png_keeps_the_earlier_video() {
    if !have_ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = nine_frames(dir.path());
    let video = dir.path().join("v.mp4");
    std::fs::write(&video, b"the earlier video").unwrap();
    let out = dir.path().join("o");
    let mut child = nimbus()
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args(["--size", "33x17", "--iterations", "3e7", "--threads", "1"])
        .args(["--video", video.to_str().unwrap(), "--no-png", "-q"])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    assert!(child.try_wait().unwrap().is_none(), "finished too soon");
    let pid = child.id();
    let ok = Command::new("kill")
        .args(["-s", "INT", &pid.to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert_eq!(std::fs::read(&video).unwrap(), b"the earlier video");
    let left: Vec<String> = entries(dir.path())
        .into_iter()
        .chain(entries(&out))
        .filter(|f| f.starts_with(".nimbus-") || f.ends_with(".png"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    // No ffmpeg child of the render is left running (it was in its own process group): none
    // names a file in the directory the temporary video was in.
    let needle = dir.path().to_str().unwrap().as_bytes();
    let running: Vec<String> = std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| std::fs::read(e.ok()?.path().join("cmdline")).ok())
        .filter(|c| c.windows(needle.len()).any(|w| w == needle))
        .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
        .collect();
    assert!(running.is_empty(), "still running: {running:?}");
}

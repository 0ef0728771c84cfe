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

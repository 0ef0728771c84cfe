//! Animations through the binary: every bundled scene renders to the right number of frames and
//! GIF frames with the documented delays, reproducibly; storyboards; `check --json`.

use std::path::Path;

use crate::util::*;

/// The frame count `nimbus check --json` reports.
fn checked_frames(scene: &Path) -> usize {
    let r = run(&["check", "--json", scene.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    for key in ["frames", "duration", "fps", "curves", "maps"] {
        assert!(v.get(key).is_some(), "check --json lacks `{key}`");
    }
    v["frames"].as_u64().unwrap() as usize
}

fn gif_frames(path: &Path) -> (u16, u16, Vec<u16>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (dec.width(), dec.height());
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        delays.push(f.delay);
    }
    (w, h, delays)
}

#[test]
fn every_bundled_scene_renders_all_frames_and_a_gif() {
    for (name, fps) in [
        ("stratus.ron", 24.0),
        ("cumulonimbus.ron", 24.0),
        ("lenticular.toml", 24.0),
    ] {
        let scene = root().join("scenes").join(name);
        let frames = checked_frames(&scene);
        assert!(frames > 1, "{name} is not animated");
        let dir = tempfile::tempdir().unwrap();
        render_ok(
            &scene,
            dir.path(),
            "64x24",
            "4000",
            &["--gif", "--compression", "fast"],
        );
        let stem = name.split('.').next().unwrap();
        let pngs: Vec<String> = entries(dir.path())
            .into_iter()
            .filter(|f| f.ends_with(".png"))
            .collect();
        assert_eq!(pngs.len(), frames, "{name}");
        assert_eq!(pngs[0], format!("{stem}_00000.png"));
        assert_eq!(pngs[frames - 1], format!("{stem}_{:05}.png", frames - 1));
        assert_eq!(decode_png(&dir.path().join(&pngs[frames / 2])).0, 64);
        let (w, h, delays) = gif_frames(&dir.path().join(format!("{stem}.gif")));
        assert_eq!((w, h), (64, 24));
        assert_eq!(delays, nimbus::output::gif_delays(fps, frames), "{name}");
        // 24 fps: whole centiseconds carried, the animation keeps its length.
        assert!(delays.iter().all(|&d| d == 4 || d == 5));
        let total: u32 = delays.iter().map(|&d| u32::from(d)).sum();
        assert!((f64::from(total) - 100.0 * frames as f64 / fps).abs() <= 1.0);
    }
}

#[test]
fn same_seed_same_bytes_and_other_seed_other_pixels() {
    let scene = root().join("scenes/lenticular.toml");
    let dir = tempfile::tempdir().unwrap();
    let render = |sub: &str, seed: &str| {
        let out = dir.path().join(sub);
        render_ok(
            &scene,
            &out,
            "48x24",
            "3000",
            &["--frames", "60..=62", "--gif", "--seed", seed],
        );
        out
    };
    let (a, b, c) = (render("a", "5"), render("b", "5"), render("c", "6"));
    assert_eq!(
        entries(&a),
        vec![
            "lenticular.gif",
            "lenticular.manifest.json",
            "lenticular_00060.png",
            "lenticular_00061.png",
            "lenticular_00062.png"
        ]
    );
    for f in entries(&a) {
        assert_eq!(
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
            "{f} differs between identical runs"
        );
    }
    assert_ne!(
        decode_png(&a.join("lenticular_00061.png")).3,
        decode_png(&c.join("lenticular_00061.png")).3
    );
}

#[test]
fn frame_and_time_select_one_frame_and_no_png_skips_pngs() {
    let scene = root().join("scenes/stratus.ron");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let s = scene.to_str().unwrap();
    let r = run(&[
        "render",
        s,
        "-o",
        d,
        "--size",
        "32x16",
        "--iterations",
        "2000",
        "--time",
        "1.01",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    // 1.01 s at 24 fps snaps to frame 24.
    assert_eq!(
        entries(dir.path()),
        vec!["stratus.manifest.json", "stratus_00024.png"]
    );
    let r = run(&[
        "render",
        s,
        "-o",
        d,
        "--size",
        "32x16",
        "--iterations",
        "2000",
        "--frames",
        "3..5",
        "--gif",
        "--no-png",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(
        entries(dir.path()),
        vec!["stratus.gif", "stratus.manifest.json", "stratus_00024.png"]
    );
    assert_eq!(gif_frames(&dir.path().join("stratus.gif")).2.len(), 2);
    let r = run(&["render", s, "-o", d, "--frame", "97"]);
    assert_eq!(r.status.code(), Some(2), "frame past the end");
    assert!(stderr(&r).contains("97 frames"), "{}", stderr(&r));
}

#[test]
fn storyboard_stacks_rows_of_side_by_side_panels() {
    let scene = root().join("scenes/cumulonimbus.ron");
    let dir = tempfile::tempdir().unwrap();
    render_ok(&scene, dir.path(), "80x30", "3000", &["--storyboard", "3"]);
    let (w, h, _, px) = decode_png(&dir.path().join("cumulonimbus_storyboard.png"));
    // Three rows of 30 pixels and two one-pixel dividers.
    assert_eq!((w, h), (80, 92));
    // The left panel of the last row shows the curves: something is drawn there.
    let last_row_left_lit = (62..92).any(|y| (0..40).any(|x| px[y * 80 + x] > 100));
    assert!(last_row_left_lit);
}

#[test]
fn a_warning_of_every_frame_is_printed_once_with_its_time_range() {
    let dir = tempfile::tempdir().unwrap();
    // P1 beyond P2 on the line P0P2: a least-squares fit in each of the 25 frames.
    let scene = write(
        dir.path(),
        "line.toml",
        "[canvas]\nsize = [32, 16]\n[render]\npoints = 5000\n[timeline]\nfps = 8\nduration = 3\n\
         [[curves]]\nname = \"line\"\n[[curves.keyframes]]\ntime = 0\n\
         control = [[-1, -1], [3, -1], [1, -1]]\n",
    );
    for args in [
        vec!["render", scene.to_str().unwrap(), "-o"],
        vec!["check", scene.to_str().unwrap()],
    ] {
        let out = dir.path().join("out");
        let mut args = args;
        if args[0] == "render" {
            args.push(out.to_str().unwrap());
        }
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
        let lines: Vec<&str> = all
            .lines()
            .filter(|l| l.contains("least-squares"))
            .collect();
        assert_eq!(lines.len(), 1, "{all}");
        assert!(
            lines[0].contains("curve 'line' from t = 0.000 s to 3.000 s (25 frames)"),
            "{all}"
        );
    }
}

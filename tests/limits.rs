//! Issue 24's limits: every count and radius capped, `check` refusing what `render` refuses,
//! flags that used to be ignored or clamped in silence, and mesh headers checked before the
//! file is read.

use std::path::Path;

use crate::util::{entries, ron_scene, run, stderr, write};

const CURVE: &str = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
const MOVING: &str = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0)), (time: 2, p1: (1, 3))]),"#;

fn code(o: &std::process::Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

/// Runs `args` in `dir` (paths relative to it).
fn run_in(dir: &Path, args: &[&str]) -> std::process::Output {
    crate::util::nimbus()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run nimbus")
}

#[test]
fn huge_filter_radii_are_refused_and_the_largest_renders_in_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    for r in ["1e308", "1e19", "4.6e18", "3000"] {
        let text = ron_scene(
            &format!("    timeline: (fps: 4, duration: 0),\n    render: (points: 5000, density_filter: (max_radius: {r})),"),
            CURVE,
        )
        .replace("    render: (points: 20000, seed: 3),\n", "");
        let scene = write(dir.path(), "g.ron", &text);
        for cmd in ["check", "render"] {
            let r =
                run(&[cmd, scene.to_str().unwrap(), "-o", "x"]
                    [..if cmd == "check" { 2 } else { 4 }]);
            assert_eq!(code(&r), 2, "{cmd} {r:?}: {}", stderr(&r));
            assert!(
                stderr(&r).contains("g.ron:4:") && stderr(&r).contains("0..=256 output pixels"),
                "{}",
                stderr(&r)
            );
        }
    }
    // The largest radius, wider than the canvas: clipped to it, rendered, counted by check.
    let text = ron_scene("", CURVE).replace(
        "render: (points: 20000, seed: 3)",
        "render: (points: 20000, seed: 3, density_filter: (max_radius: 256))",
    );
    let scene = write(dir.path(), "wide.ron", &text);
    let out = dir.path().join("out");
    let r = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let r = run(&["check", scene.to_str().unwrap()]);
    let said = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(
        said.contains("density filter") && said.contains("MiB per frame"),
        "{said}"
    );
    // ... and the budget counts it.
    let r = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--max-memory",
        "1M",
    ]);
    assert_eq!(code(&r), 2);
    assert!(stderr(&r).contains("the density filter"), "{}", stderr(&r));
}

#[test]
fn counts_past_their_caps_are_refused_naming_the_flag_or_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.ron", &ron_scene("", CURVE));
    let s = scene.to_str().unwrap();
    let o = dir.path().join("o");
    let r = run(&[
        "render",
        s,
        "-o",
        o.to_str().unwrap(),
        "--iterations",
        "1e19",
    ]);
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("--iterations") && stderr(&r).contains("1e13"),
        "{}",
        stderr(&r)
    );
    let text = ron_scene("", CURVE).replace("points: 20000", "points: 18446744073709551615");
    let big = write(dir.path(), "p.ron", &text);
    let r = run(&["check", big.to_str().unwrap()]);
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("p.ron:3:") && stderr(&r).contains("at most 1e13"),
        "{}",
        stderr(&r)
    );
    for fps in ["1e-300", "2e6"] {
        let text = ron_scene(&format!("    timeline: (fps: {fps}, duration: 1),"), CURVE);
        let f = write(dir.path(), "f.ron", &text);
        let r = run(&["check", f.to_str().unwrap()]);
        assert_eq!(code(&r), 2, "{fps}");
        assert!(
            stderr(&r).contains("f.ron:4:") && stderr(&r).contains("fps must be"),
            "{}",
            stderr(&r)
        );
    }
}

#[test]
fn check_estimates_the_time_and_refuses_what_render_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let ok = write(dir.path(), "s.ron", &ron_scene("", CURVE));
    let r = run(&["check", ok.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let secs = v["estimated_seconds"].as_f64().unwrap();
    let rate = v["points_per_second"].as_f64().unwrap();
    let threads = v["threads"].as_f64().unwrap();
    assert!(secs > 0.0 && rate > 1e6, "{v}");
    assert!((secs * rate * threads / 20_000.0 - 1.0).abs() < 1e-9, "{v}");
    // 192 GiB of histograms: check refuses it as render does, with the same message.
    let text = ron_scene("", CURVE).replace(
        "size: (64, 32), supersample: 1",
        "size: (16384, 16384), supersample: 8",
    );
    let huge = write(dir.path(), "huge.ron", &text);
    let c = run(&["check", huge.to_str().unwrap()]);
    let r = run(&[
        "render",
        huge.to_str().unwrap(),
        "-o",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!((code(&c), code(&r)), (2, 2));
    let line = |o: &std::process::Output| stderr(o).lines().next().unwrap_or("").to_string();
    assert_eq!(line(&c), line(&r));
    assert!(line(&c).contains("--max-memory"), "{}", line(&c));
    let c = run(&["check", huge.to_str().unwrap(), "--max-memory", "1T"]);
    assert!(c.status.success(), "{}", stderr(&c));
}

#[test]
fn check_refuses_measure_jobs_render_would_refuse() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
    std::fs::create_dir(dir.path().join("b")).unwrap();
    write(
        dir.path(),
        "b/bad.off",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    write(
        dir.path(),
        "good.off",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    let broken = ron_scene(r#"    jobs: [(mesh: "bad.off", measure: [])],"#, CURVE);
    let twice = ron_scene(
        r#"    jobs: [(mesh: "good.off", measure: []), (mesh: "b/bad.off", measure: []), (mesh: "good.off", measure: [])],"#,
        CURVE,
    );
    for (name, text, says) in [
        ("broken.ron", broken, "bad.off"),
        ("twice.ron", twice, "job 1 already measures a mesh named"),
    ] {
        write(dir.path(), name, &text);
        let c = run_in(dir.path(), &["check", name]);
        let r = run_in(dir.path(), &["render", name, "-o", "out"]);
        assert_eq!((code(&c), code(&r)), (2, 2), "{name}: {}", stderr(&c));
        let first = |o: &std::process::Output| stderr(o).lines().next().unwrap_or("").to_string();
        assert_eq!(first(&c), first(&r), "{name}");
        assert!(first(&c).contains(says), "{name}: {}", first(&c));
        // Refused before any frame: nothing rendered.
        assert!(entries(&dir.path().join("out")).is_empty(), "{name}");
    }
    let c = run_in(dir.path(), &["check", "twice.ron"]);
    assert!(stderr(&c).contains("twice.ron:4:"), "{}", stderr(&c));
}

#[test]
fn points_ply_follows_the_rules_of_the_other_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "m.ron", &ron_scene("", MOVING));
    let s = scene.to_str().unwrap();
    let ply = dir.path().join("p.ply");
    let p = ply.to_str().unwrap();
    let r = run(&["render", s, "--time", "99", "--points-ply", p, "100"]);
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("--time 99 is past the end"),
        "{}",
        stderr(&r)
    );
    for extra in [
        &["--video", "v.mp4"][..],
        &["--shard", "1/2"],
        &["--resume", "-o", "x"],
    ] {
        let mut args = vec!["render", s, "--frame", "0", "--points-ply", p, "100"];
        args.extend_from_slice(extra);
        let r = run(&args);
        assert_eq!(code(&r), 2, "{extra:?}: {}", stderr(&r));
        assert!(
            stderr(&r).contains("cannot be used with"),
            "{extra:?}: {}",
            stderr(&r)
        );
    }
    for (n, says) in [
        ("18446744073709551615", "at most 1e13"),
        ("1e12", "--max-disk"),
        ("lots", "whole number"),
    ] {
        let r = run(&["render", s, "--frame", "0", "--points-ply", p, n]);
        assert_eq!(code(&r), 2, "{n}: {}", stderr(&r));
        assert!(stderr(&r).contains(says), "{n}: {}", stderr(&r));
    }
    assert!(!ply.exists());
    let r = run(&["render", s, "--frame", "0", "--points-ply", p, "2e3"]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(std::fs::read(&ply).unwrap().len() > 2000 * 15);
}

#[test]
fn a_video_path_that_cannot_be_written_fails_before_any_frame() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.ron", &ron_scene("", CURVE));
    let s = scene.to_str().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(dir.path().join("v.mp4")).unwrap();
    for video in ["v.mp4", "missing/v.mp4"] {
        let v = dir.path().join(video);
        let r = run(&[
            "render",
            s,
            "-o",
            out.to_str().unwrap(),
            "--video",
            v.to_str().unwrap(),
        ]);
        assert_eq!(code(&r), 2, "{video}: {}", stderr(&r));
        assert!(entries(&out).is_empty(), "{video}: rendered before failing");
    }
}

#[test]
fn camera_width_with_perspective_and_tiny_fovs_are_refused() {
    const CUBIC: &str = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, 2, 0), p2: (2, 0, 1), p3: (3, 1, 0))]),"#;
    let dir = tempfile::tempdir().unwrap();
    for (camera, says) in [
        ("camera: (width: 4),", "perspective (fov the default 35)"),
        ("camera: (fov: 20, width: 4),", "perspective (fov 20)"),
        (
            "camera: (fov: 0, keyframes: [(time: 0, fov: 30), (time: 1, width: 2)]),",
            "camera keyframe 1",
        ),
        ("camera: (fov: 1e-4),", "[0.1, 179)"),
    ] {
        let scene = write(dir.path(), "c.ron", &ron_scene(camera, CUBIC));
        let r = run(&["check", scene.to_str().unwrap()]);
        assert_eq!(code(&r), 2, "{camera}");
        assert!(
            stderr(&r).contains("c.ron:4:") && stderr(&r).contains(says),
            "{camera}: {}",
            stderr(&r)
        );
    }
    // The narrowest field of view still draws the cloud: as many lit pixels as the default.
    let lit = |fov: &str| {
        let name = format!("n{}.ron", fov.replace('.', "_"));
        let text = ron_scene(&format!("camera: (fov: {fov}),"), CUBIC);
        let scene = write(dir.path(), &name, &text);
        let out = dir.path().join("out");
        let r = run(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        let png = out.join(format!("{}_00000.png", name.trim_end_matches(".ron")));
        let (_, _, channels, pixels) = crate::util::decode_png(&png);
        pixels.chunks(channels).filter(|p| p[0] > 40).count()
    };
    let (narrow, default) = (lit("0.1"), lit("35"));
    assert!(
        default > 20 && 2 * narrow >= default,
        "{narrow} lit at fov 0.1, {default} at 35"
    );
}

#[test]
fn mesh_flags_out_of_range_are_refused_not_clamped() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = crate::util::small_molar(dir.path());
    let png = dir.path().join("v.png");
    let p = png.to_str().unwrap();
    for ss in ["0", "9", "4294967295"] {
        let r = run(&["view", &mesh, "-o", p, "--supersample", ss]);
        assert_eq!(code(&r), 2, "--supersample {ss}");
        assert!(stderr(&r).contains("--supersample"), "{}", stderr(&r));
    }
    let views = vec!["top"; 65].join(",");
    let r = run(&["view", &mesh, "-o", p, "--views", &views]);
    assert_eq!(code(&r), 2);
    assert!(stderr(&r).contains("at most 64 views"), "{}", stderr(&r));
    let views = vec!["top"; 20].join(",");
    let r = run(&["view", &mesh, "-o", p, "--views", &views]);
    assert!(r.status.success(), "{}", stderr(&r));
    let (w, h, _, _) = crate::util::decode_png(&png);
    assert!(w <= 8192 && w == 20 * h, "{w}x{h}");
    for (flag, value) in [
        ("--steps", "4294967295"),
        ("--steps", "361"),
        ("--rotation", "1e308"),
        ("--step-size", "1e308"),
    ] {
        let r = run(&["measure", &mesh, flag, value]);
        assert_eq!(code(&r), 2, "{flag} {value}");
        assert!(stderr(&r).contains(&flag[2..]), "{flag}: {}", stderr(&r));
    }
    let r = run(&["measure", &mesh, "--map", "dne", "-o", p, "--csv", "x.csv"]);
    assert_eq!(code(&r), 2);
    assert!(stderr(&r).contains("cannot be used with"), "{}", stderr(&r));
    let r = run_in(
        dir.path(),
        &["measure", &mesh, "--csv", "-", "--only", "dne"],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        String::from_utf8_lossy(&r.stdout).starts_with("mesh,faces,"),
        "{r:?}"
    );
    assert!(!dir.path().join("-").exists());
}

#[test]
fn assemble_refuses_frame_rates_a_gif_cannot_play() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "s.ron",
        &ron_scene("    timeline: (fps: 4, duration: 0.5),", CURVE),
    );
    let out = dir.path().join("out");
    crate::util::render_ok(&scene, &out, "16x8", "2000", &[]);
    let gif = dir.path().join("a.gif");
    for fps in ["1000", "0.001", "51"] {
        let r = run(&[
            "assemble",
            out.to_str().unwrap(),
            "-o",
            gif.to_str().unwrap(),
            "--fps",
            fps,
        ]);
        assert_eq!(code(&r), 2, "--fps {fps}");
        assert!(
            stderr(&r).contains("not a GIF frame rate"),
            "{}",
            stderr(&r)
        );
    }
    assert!(!gif.exists());
    let r = run(&[
        "assemble",
        out.to_str().unwrap(),
        "-o",
        gif.to_str().unwrap(),
        "--fps",
        "50",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
}

#[test]
fn a_gigabyte_of_zeros_fails_on_its_header_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["off", "ply", "obj", "stl"] {
        let path = dir.path().join(format!("z.{ext}"));
        // Sparse: a gigabyte on paper, nothing on disk.
        std::fs::File::create(&path)
            .unwrap()
            .set_len(1 << 30)
            .unwrap();
        let png = dir.path().join("z.png");
        let r = run(&["view", path.to_str().unwrap(), "-o", png.to_str().unwrap()]);
        assert_eq!(code(&r), 2, "{ext}: {}", stderr(&r));
        // The message names the head's problem (a NUL byte, no facets, not `ply`, not `OFF`)
        // in a line; the whole file's reader quoted a gigabyte-long token.
        assert!(stderr(&r).len() < 400, "{ext}: {}", stderr(&r));
        assert!(
            stderr(&r).contains(&format!("z.{ext}")),
            "{ext}: {}",
            stderr(&r)
        );
    }
    // The label reader too: it quoted the gigabyte-long token (45 s, 4 GB).
    let mesh = write(
        dir.path(),
        "t.off",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    let seg = dir.path().join("z.seg");
    std::fs::File::create(&seg)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    let png = dir.path().join("z.png");
    let r = run(&[
        "view",
        mesh.to_str().unwrap(),
        "--labels",
        seg.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("z.seg: byte offset 0: not a .seg label file: it holds a NUL byte"),
        "{}",
        stderr(&r)
    );
}

#[test]
fn warmups_world_lengths_and_turntable_delays_past_their_ranges_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let text = ron_scene("", CURVE).replace("seed: 3", "seed: 3, warmup: 4294967295");
    let scene = write(dir.path(), "w.ron", &text);
    let r = run(&["check", scene.to_str().unwrap()]);
    assert_eq!(code(&r), 2);
    assert!(
        stderr(&r).contains("w.ron:3:") && stderr(&r).contains("at most 1000000 steps"),
        "{}",
        stderr(&r)
    );
    // A view or camera so wide the cloud is under a pixel: refused, not an empty picture.
    let wide = ron_scene("    view: (centre: (0, 0), width: 1e308),", CURVE);
    let cubic = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, 2, 0), p2: (2, 0, 1), p3: (3, 1, 0))]),"#;
    let far = ron_scene("    camera: (distance: 1e300),", cubic);
    for (name, text) in [("wide.ron", wide), ("far.ron", far)] {
        let scene = write(dir.path(), name, &text);
        let r = run(&["check", scene.to_str().unwrap()]);
        assert_eq!(code(&r), 2, "{name}");
        assert!(
            stderr(&r).contains(&format!("{name}:4:")) && stderr(&r).contains("at most 1e13"),
            "{}",
            stderr(&r)
        );
    }
    let mesh = crate::util::small_molar(dir.path());
    let gif = dir.path().join("t.gif");
    let g = gif.to_str().unwrap();
    for (frames, seconds) in [("720", "1"), ("1", "3600")] {
        let args = [
            "view",
            &mesh,
            "-o",
            g,
            "--size",
            "16x16",
            "--turntable",
            frames,
        ];
        let r = run(&[&args[..], &["--turn-seconds", seconds]].concat());
        assert_eq!(code(&r), 2, "{frames} frames in {seconds} s");
        assert!(
            stderr(&r).contains("a GIF shows a frame for 2 to 65535"),
            "{}",
            stderr(&r)
        );
    }
    assert!(!gif.exists());
}

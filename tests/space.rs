//! 3-D scenes (issue 17): bad input names the file, line and column; `check` refuses a divergent
//! 3-D pool by name; frames render, deterministically for any thread count; PLY point clouds.

use crate::util::*;

/// Runs `nimbus ARGS` on a scene with `text` in a fresh directory: (exit code, stderr, files
/// written to `out`).
fn run_scene(name: &str, text: &str, cmd: &str, extra: &[&str]) -> (i32, String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), name, text);
    let out = dir.path().join("out");
    let mut args = vec![cmd, scene.to_str().unwrap()];
    if cmd == "render" {
        args.extend(["-o", out.to_str().unwrap()]);
    }
    args.extend_from_slice(extra);
    let r = run(&args);
    (r.status.code().unwrap_or(-1), stderr(&r), entries(&out))
}

const CUBIC: &str = r#"(name: "c", keyframes: [(time: 0, control: [(0, 0, 0), (1, 2, 0.5), (3, -1, 2), (4, 1, -1)])]),"#;

#[test]
fn space_bad_input_exits_2_with_file_line_and_column() {
    let cases: [(&str, String, &str, &str); 6] = [
        (
            "mix.ron",
            ron_scene(
                "",
                r#"(name: "c", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, 2, 1), p2: (2, 0))]),"#,
            ),
            "has 2 coordinates but",
            "mix.ron:6:",
        ),
        (
            "four.ron",
            ron_scene(
                "",
                r#"(name: "c", keyframes: [(time: 0, control: [(0, 0), (1, 2), (2, 1), (3, 0)])]),"#,
            ),
            "need a 3-D scene",
            "four.ron:6:",
        ),
        (
            "fov.ron",
            ron_scene("camera: (fov: 179),", CUBIC),
            "fov must be 0 (orthographic) or lie in [0.1, 179)",
            "fov.ron:",
        ),
        (
            "fovneg.ron",
            ron_scene("camera: (fov: -5),", CUBIC),
            "fov must be 0 (orthographic) or lie in [0.1, 179)",
            "fovneg.ron:",
        ),
        (
            "dist.ron",
            ron_scene("camera: (distance: 0),", CUBIC),
            "positive",
            "dist.ron:",
        ),
        (
            "width.ron",
            ron_scene("camera: (fov: 0, width: -2),", CUBIC),
            "positive",
            "width.ron:",
        ),
    ];
    for (name, text, message, at) in cases {
        let (code, err, files) = run_scene(name, &text, "render", &[]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(message), "{name}: {err}");
        assert!(err.contains(at), "{name}: {err}");
        // file:line:col, not just the file.
        let after = &err[err.find(at).unwrap() + name.len()..];
        let digits: String = after
            .chars()
            .skip(1)
            .take_while(|c| c.is_ascii_digit() || *c == ':')
            .collect();
        assert!(
            digits.matches(':').count() >= 1,
            "{name}: no line:col in {err}"
        );
        assert!(files.is_empty(), "{name}");
    }
}

#[test]
fn space_camera_in_a_2d_scene_is_an_error() {
    let text = ron_scene(
        "camera: (azimuth: 10),",
        r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#,
    );
    let (code, err, _) = run_scene("cam2d.ron", &text, "render", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("needs a 3-D scene"), "{err}");
}

#[test]
fn space_check_refuses_a_divergent_pool_naming_its_curves() {
    // The 2-D known divergent pair raised to cubics with one control point lifted off the plane:
    // each curve alone contracts, the pool inherits the pair's positive exponent.
    let text = ron_scene(
        "",
        r#"(name: "left", keyframes: [(time: 0, control: [(0, 0, 0), (2, 0.6666666666667, 0), (2.3333333333333, 0.6666666666667, 0.3), (1, 0, 0)])]),
        (name: "right", keyframes: [(time: 0, control: [(0, 0, 0), (0.6666666666667, 2, 0), (0.6666666666667, 2.3333333333333, 0.3), (0, 1, 0)])]),"#,
    );
    let (code, err, _) = run_scene("diverge.ron", &text, "check", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("diverges"), "{err}");
    assert!(err.contains("'left'") || err.contains("'right'"), "{err}");
}

#[test]
fn space_frames_render_and_ignore_the_thread_count() {
    let text = format!(
        "Scene(\n canvas: (size: (96, 64), supersample: 1, layout: \"side-by-side\"),\n \
         render: (points: 20000, seed: 3),\n timeline: (fps: 2),\n \
         camera: (azimuth: 40, elevation: 25, fov: 30, fog: 3, revolution: 8),\n curves: [\n{CUBIC}\n{}\n ],\n)\n",
        r#"(name: "d", keyframes: [(time: 0, control: [(4, 1, -1), (2, 3, 0), (1, 0, 2), (0, 0, 0)]), (time: 1, p1: (2, 4, 1))]),"#
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "sky.ron", &text);
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    for (out, threads) in [(&a, "1"), (&b, "2")] {
        let r = render_ok(&scene, out, "96x64", "200000", &["--threads", threads]);
        assert!(r.status.success(), "{}", stderr(&r));
    }
    let frames = entries(&a);
    assert!(
        frames.iter().filter(|f| f.ends_with(".png")).count() >= 2,
        "{frames:?}"
    );
    for f in frames.iter().filter(|f| f.ends_with(".png")) {
        let (w, h, _, pa) = decode_png(&a.join(f));
        let (_, _, _, pb) = decode_png(&b.join(f));
        assert_eq!((w, h), (96, 64));
        assert_eq!(pa, pb, "{f} differs between 1 and 2 threads");
        assert!(pa.iter().any(|&v| v > 64), "{f} is blank");
    }
}

/// The vertices of a binary PLY written by `--points-ply`.
fn read_ply(path: &std::path::Path) -> Vec<([f32; 3], [u8; 3])> {
    let bytes = std::fs::read(path).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let end = text.find("end_header\n").unwrap() + "end_header\n".len();
    assert!(text.starts_with("ply\nformat binary_little_endian 1.0\n"));
    bytes[end..]
        .chunks_exact(15)
        .map(|v| {
            let f = |i: usize| f32::from_le_bytes(v[4 * i..4 * i + 4].try_into().unwrap());
            ([f(0), f(1), f(2)], [v[12], v[13], v[14]])
        })
        .collect()
}

#[test]
fn space_points_ply_for_2d_and_3d_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let flat = write(
        dir.path(),
        "flat.ron",
        &ron_scene(
            "",
            r##"(name: "c", colour: "#ff0000", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"##,
        ),
    );
    let ply = dir.path().join("flat.ply");
    let r = run(&[
        "render",
        flat.to_str().unwrap(),
        "--frame",
        "0",
        "--points-ply",
        ply.to_str().unwrap(),
        "500",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let v = read_ply(&ply);
    assert_eq!(v.len(), 500);
    // On the parabola B(t) = (2t, 4t(1 - t)), z = 0, red.
    for (p, c) in &v {
        let t = p[0] / 2.0;
        assert!(
            (p[1] - 4.0 * t * (1.0 - t)).abs() < 1e-3 && p[2] == 0.0,
            "{p:?}"
        );
        assert_eq!(*c, [255, 0, 0]);
    }
    let space = write(dir.path(), "space.ron", &ron_scene("", CUBIC));
    let ply = dir.path().join("space.ply");
    let r = run(&[
        "render",
        space.to_str().unwrap(),
        "--frame",
        "0",
        "--points-ply",
        ply.to_str().unwrap(),
        "300",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let v = read_ply(&ply);
    assert_eq!(v.len(), 300);
    assert!(
        v.iter().any(|(p, _)| p[2].abs() > 0.1),
        "3-D points have depth"
    );
    // No frame given: a usage error, nothing written.
    let none = dir.path().join("none.ply");
    let r = run(&[
        "render",
        space.to_str().unwrap(),
        "--points-ply",
        none.to_str().unwrap(),
        "10",
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(!none.exists());
}

#[test]
fn space_bundled_cumulus_checks() {
    let scene = root().join("scenes/cumulus-3d.ron");
    let r = run(&["check", scene.to_str().unwrap()]);
    assert!(r.status.success(), "{}", stderr(&r));
    let out = String::from_utf8_lossy(&r.stdout);
    assert!(
        out.contains("8 curves") && out.contains("49 frames"),
        "{out}"
    );
    assert!(!stderr(&r).contains("warning"), "{}", stderr(&r));
}

#[test]
fn space_a_2d_scene_at_z_0_seen_face_on_lights_the_same_pixels() {
    let curves = [
        ("top", [(-10.0, 0.0), (0.0, 1.0), (10.0, 0.0)]),
        ("bottom", [(-10.0, -3.0), (0.0, -4.0), (10.0, -3.0)]),
        ("fall", [(-10.0, 0.0), (0.0, -1.5), (10.0, -3.0)]),
        ("rise", [(-10.0, -3.0), (0.0, -1.5), (10.0, 0.0)]),
    ];
    let block = |z: bool| {
        curves
            .iter()
            .map(|(name, p)| {
                let pt = |(x, y): (f64, f64)| {
                    if z {
                        format!("({x}, {y}, 0)")
                    } else {
                        format!("({x}, {y})")
                    }
                };
                format!(
                    "(name: \"{name}\", keyframes: [(time: 0, control: [{}, {}, {}])]),",
                    pt(p[0]),
                    pt(p[1]),
                    pt(p[2])
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let head = "canvas: (size: (160, 64), supersample: 1), render: (points: 300000, seed: 5, tone: \"points\"),";
    let flat = format!(
        "Scene({head} view: (centre: (0, -1.5), width: 24), curves: [{}])",
        block(false)
    );
    let space = format!(
        "Scene({head} camera: (target: (0, -1.5, 0), azimuth: 0, elevation: 90, distance: 10, fov: 0, width: 24), curves: [{}])",
        block(true)
    );
    let dir = tempfile::tempdir().unwrap();
    let mut lit = Vec::new();
    for (name, text) in [("flat.ron", flat), ("space.ron", space)] {
        let scene = write(dir.path(), name, &text);
        let out = dir.path().join(name.replace(".ron", ""));
        let r = render_ok(&scene, &out, "160x64", "300000", &[]);
        assert!(r.status.success(), "{}", stderr(&r));
        let png = entries(&out)
            .into_iter()
            .find(|f| f.ends_with(".png"))
            .unwrap();
        let (_, _, channels, px) = decode_png(&out.join(png));
        lit.push(px.chunks(channels).map(|p| p[0] > 0).collect::<Vec<bool>>());
    }
    let differ = lit[0].iter().zip(&lit[1]).filter(|(a, b)| a != b).count();
    let on = lit[0].iter().filter(|&&v| v).count();
    assert!(on > 1000, "{on} lit pixels");
    // The planar rule gives the 2-D maps in the x-y plane; walkers differ only by f32 rounding.
    assert!(differ * 200 <= on, "{differ} of {on} lit pixels differ");
}

#[test]
fn space_toml_points_take_three_coordinates_but_not_four_and_stay_bounded() {
    let scene = |p1: &str, size: &str| {
        format!(
            "[canvas]\nsize = {size}\n\n[[curves]]\nname = \"c\"\n\n[[curves.keyframes]]\ntime = 0\n\
             control = [[0, 0, 0], {p1}, [3, -1, 2], [4, 1, -1]]\n"
        )
    };
    // A 3-D TOML scene with three-coordinate points (and a 2-D size) checks.
    let (code, err, _) = run_scene("ok.toml", &scene("[1, 2, 0.5]", "[64, 48]"), "check", &[]);
    assert_eq!(code, 0, "{err}");
    // A fourth coordinate is refused, not dropped, at the point.
    let (code, err, _) = run_scene(
        "four.toml",
        &scene("[1, 2, 0.5, 9]", "[64, 48]"),
        "check",
        &[],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("2 or 3 coordinates") && err.contains("four.toml:"),
        "{err}"
    );
    // The size stays a pair: a third element is refused.
    let (code, err, _) = run_scene(
        "size.toml",
        &scene("[1, 2, 0.5]", "[64, 48, 3]"),
        "check",
        &[],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("size.toml:"), "{err}");
    // A 3-D coordinate beyond the bound is refused like a 2-D one.
    let (code, err, _) = run_scene("big.toml", &scene("[1, 2, 1e13]", "[64, 48]"), "check", &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("at most 1e12") && err.contains("big.toml:"),
        "{err}"
    );
}

#[test]
fn space_fog_keyframed_from_off_rolls_in_as_the_keyframes_say() {
    use nimbus::pipeline::{Overrides, frame_settings};
    // No fog at t = 0, a halving distance of 2 at t = 4: linear in the fog's rate, so half the
    // rate (twice the distance) halfway, and a quarter of it at t = 1.
    let text = format!(
        "Scene(\n canvas: (size: (64, 48), supersample: 1),\n render: (points: 20000, seed: 3),\n \
         camera: (azimuth: 40, keyframes: [(time: 4, fog: 2)]),\n curves: [\n{CUBIC}\n ],\n)\n"
    );
    let scene = nimbus::scene::parse_scene(&text, std::path::Path::new("fog.ron")).unwrap();
    let settings = frame_settings(&scene, &Overrides::default()).unwrap();
    let rig = settings.rig.unwrap();
    let halving = |t: f64| rig.camera_at(t).1.map(|f| f.halving);
    assert_eq!(halving(0.0), None);
    for (t, want) in [(1.0, 8.0), (2.0, 4.0), (4.0, 2.0), (5.0, 2.0)] {
        let got = halving(t).unwrap();
        assert!((got - want).abs() < 1e-9, "t = {t}: {got}, want {want}");
    }
}

#[test]
fn space_a_view_margin_and_a_cubic_copy_of_a_quadratic_are_refused_where_written() {
    let quad =
        r#"(name: "q", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, 2, 1), p2: (2, 0, 0))]),"#;
    let copy = r#"(name: "d", copy: "q", keyframes: [(time: 0, p3: (3, 1, 1))]),"#;
    for (name, text, message, at) in [
        (
            "margin.ron",
            ron_scene("    view: (margin: 0.3),", CUBIC),
            "framed by `camera`",
            "margin.ron:4:5",
        ),
        (
            "copy.ron",
            ron_scene("", &format!("{quad}\n{copy}")),
            "copies 'q', a quadratic, and a copy has its source's degree",
            "copy.ron:7:",
        ),
    ] {
        let (code, err, _) = run_scene(name, &text, "check", &[]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(message), "{name}: {err}");
        assert!(err.contains(at), "{name}: {err}");
    }
    // A copy of a cubic is still a cubic, and may move its p3.
    let copy = r#"(name: "d", copy: "c", keyframes: [(time: 1, p3: (3, 1, 1))]),"#;
    let (code, err, _) = run_scene(
        "ok.ron",
        &ron_scene("", &format!("{CUBIC}\n{copy}")),
        "check",
        &[],
    );
    assert_eq!(code, 0, "{err}");
}

#[test]
fn keyframes_typed_exactly_a_microsecond_apart_are_accepted() {
    let dir = tempfile::tempdir().unwrap();
    for (t0, t1, ok) in [
        ("1", "1.000001", true),
        ("0.000001", "0.000002", true),
        ("1000", "1000.000001", true),
        ("1", "1.0000009", false),
    ] {
        let curve = format!(
            r#"(name: "c", keyframes: [(time: {t0}, p0: (0, 0), p1: (1, 2), p2: (2, 0)), (time: {t1}, p1: (1, 1))]),"#
        );
        let scene = write(
            dir.path(),
            "gap.ron",
            &ron_scene("    timeline: (fps: 1, duration: 1001),", &curve),
        );
        let r = run(&["check", scene.to_str().unwrap(), "-q"]);
        assert_eq!(r.status.success(), ok, "{t0} -> {t1}: {}", stderr(&r));
        if !ok {
            assert!(
                stderr(&r).contains("at least 1e-6 s apart"),
                "{}",
                stderr(&r)
            );
        }
    }
}

/// A 3-D scene whose camera narrows its fov from 35 to 12 degrees over 3 s, the cloud barely
/// changing; `camera` is put in as given.
fn narrowing(camera: &str, timeline: &str) -> String {
    format!(
        "Scene(
    canvas: (size: (96, 48), supersample: 1),
    render: (points: 40000, seed: 3),
    {timeline}
    camera: {camera},
    curves: [
        (name: \"a\", keyframes: [
            (time: 0, p0: (0, 0, 0), p1: (1, 2, 1), p2: (2, 0, 0)),
            (time: 1, p1: (1, 2.5, 1)),
        ]),
        (name: \"b\", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, -1, 0.5), p2: (2, 0.5, 0))]),
    ],
)
"
    )
}

#[test]
fn space_a_fitted_camera_keeps_the_cloud_inside_after_its_fov_narrows() {
    let dir = tempfile::tempdir().unwrap();
    let text = narrowing(
        "(keyframes: [(time: 3, fov: 12)])",
        "timeline: (fps: 8, duration: 3),",
    );
    let scene = write(dir.path(), "cam.ron", &text);
    let out = dir.path().join("o");
    for frame in ["0", "24"] {
        let r = run(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--frame",
            frame,
            "-q",
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        let (w, h, channels, px) =
            decode_png(&out.join(format!("cam_{:05}.png", frame.parse::<u32>().unwrap())));
        let lit = |x: u32, y: u32| {
            let i = ((y * w + x) as usize) * channels;
            px[i..i + channels.min(3)].iter().any(|&v| v > 0)
        };
        let border = (0..w)
            .flat_map(|x| [(x, 0), (x, h - 1)])
            .chain((0..h).flat_map(|y| [(0, y), (w - 1, y)]))
            .filter(|&(x, y)| lit(x, y))
            .count();
        assert_eq!(
            border, 0,
            "frame {frame}: the cloud touches the panel's edge"
        );
        let all = (0..w)
            .flat_map(|x| (0..h).map(move |y| (x, y)))
            .filter(|&(x, y)| lit(x, y))
            .count();
        assert!(all > 100, "frame {frame}: {all} lit pixels");
    }
}

#[test]
fn space_camera_keyframes_after_the_curves_last_one_are_honoured() {
    let dir = tempfile::tempdir().unwrap();
    // No duration: the curves stop at 1 s, the camera turns on until 3 s.
    let text = narrowing(
        "(keyframes: [(time: 3, azimuth: 120)])",
        "timeline: (fps: 4),",
    );
    let scene = write(dir.path(), "late.ron", &text);
    let r = run(&["check", scene.to_str().unwrap(), "--json"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["frames"], 13, "3 s at 4 fps: {v}");
}

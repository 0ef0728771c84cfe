//! Bad scenes and flags: a clear message naming the file, line and column, exit code 2, no
//! output file.

use crate::util::*;

/// Runs `render` on a scene with `text` and returns (exit code, stderr, files written).
fn render_bad(name: &str, text: &str, extra: &[&str]) -> (i32, String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), name, text);
    let out = dir.path().join("out");
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    (r.status.code().unwrap_or(-1), stderr(&r), entries(&out))
}

const CURVE: &str = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;

#[test]
fn split_outside_unit_interval_points_at_the_value() {
    let text = ron_scene(
        "",
        r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0), u: 1.5)]),"#,
    );
    let (code, err, files) = render_bad("u.ron", &text, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("u must lie strictly between 0 and 1"), "{err}");
    // Line 6, column 74 is the bad value; the snippet shows its line.
    assert!(err.contains("u.ron:6:74"), "{err}");
    assert!(err.contains("u: 1.5"), "{err}");
    assert!(files.is_empty());
}

#[test]
fn nan_and_infinite_coordinates_are_refused() {
    for bad in ["NaN", "inf"] {
        let text = ron_scene(
            "",
            &format!(
                r#"(name: "c", keyframes: [(time: 0, p0: ({bad}, 0), p1: (1, 2), p2: (2, 0))]),"#
            ),
        );
        let (code, err, files) = render_bad("nan.ron", &text, &[]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("finite"), "{err}");
        assert!(files.is_empty());
    }
}

#[test]
fn zero_curves_is_an_error() {
    let (code, err, _) = render_bad("empty.ron", &ron_scene("", ""), &[]);
    assert_eq!(code, 2);
    assert!(err.contains("no curves"), "{err}");
}

#[test]
fn zero_size_canvas_is_an_error() {
    let text = ron_scene("", CURVE).replace("size: (64, 32)", "size: (0, 32)");
    let (code, err, files) = render_bad("zero.ron", &text, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("canvas size"), "{err}");
    assert!(files.is_empty());
    let (code, err, _) = render_bad("zero2.ron", &ron_scene("", CURVE), &["--size", "0x10"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn divergent_pooled_ifs_names_the_curves() {
    let curves = r#"(name: "wide", keyframes: [(time: 0, p0: (0, 0), p1: (3, 1), p2: (1, 0))]),
        (name: "tall", keyframes: [(time: 0, p0: (0, 0), p1: (1, 3), p2: (0, 1))]),"#;
    let (code, err, files) = render_bad("div.ron", &ron_scene("", curves), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("diverges"), "{err}");
    assert!(err.contains("'wide'") || err.contains("'tall'"), "{err}");
    assert!(files.is_empty());
}

#[test]
fn canvas_over_the_memory_budget_is_refused_with_the_estimate() {
    let text = ron_scene("", CURVE).replace(
        "size: (64, 32), supersample: 1",
        "size: (16384, 16384), supersample: 8",
    );
    let (code, err, files) = render_bad("huge.ron", &text, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("GiB") && err.contains("--max-memory"), "{err}");
    assert!(files.is_empty());
}

#[test]
fn unknown_field_suggests_the_nearest_name() {
    let text = ron_scene("    rendr: (),", CURVE);
    let (code, err, _) = render_bad("typo.ron", &text, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `render`?"), "{err}");
}

#[test]
fn missing_scene_file_is_bad_input() {
    let r = run(&[
        "render",
        "/nonexistent/scene.ron",
        "-o",
        "/tmp/nimbus-never",
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("/nonexistent/scene.ron"));
}

/// (code, stderr) of `check` on a scene.
fn check_bad(name: &str, text: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), name, text);
    let r = run(&["check", scene.to_str().unwrap()]);
    (r.status.code().unwrap_or(-1), stderr(&r))
}

/// `file:line:col` of byte `at` of `text` (1-based, columns in characters).
fn place(file: &str, text: &str, at: usize) -> String {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    format!("{file}:{line}:{col}")
}

#[test]
fn keyframe_times_going_backwards_point_at_the_keyframe() {
    let curves = r#"(name: "c", keyframes: [(time: 1, p0: (0, 0), p1: (1, 2), p2: (2, 0)), (time: 0.5, p1: (1, 3))]),"#;
    let ron = ron_scene("", curves);
    let toml = "[[curves]]\nname = \"c\"\n\n[[curves.keyframes]]\ntime = 1\np0 = [0, 0]\n\
                p1 = [1, 2]\np2 = [2, 0]\n\n[[curves.keyframes]]\ntime = 1\np1 = [1, 3]\n"
        .to_string();
    let camera_ron = r#"(
    camera: (azimuth: 20, keyframes: [(time: 0, azimuth: 10), (time: 3), (time: 2, azimuth: 20)]),
    curves: [(name: "a", keyframes: [(time: 0, p0: (0, 0, 0), p1: (1, 2, 1), p2: (2, 0, 0))])],
)"#
    .to_string();
    let camera_toml = "[camera]\nazimuth = 20\n\n[[camera.keyframes]]\ntime = 1\n\n\
                       [[camera.keyframes]]\ntime = 1\n\n[[curves]]\nname = \"a\"\n\n\
                       [[curves.keyframes]]\ntime = 0\np0 = [0, 0, 0]\np1 = [1, 2, 1]\np2 = [2, 0, 0]\n"
        .to_string();
    // (file, text, what the message names, which `time` key is the offending keyframe's)
    let cases = [
        ("back.ron", ron, "curve 'c'", "time:", 1),
        ("back.toml", toml, "curve 'c'", "time =", 1),
        ("camera.ron", camera_ron, "camera keyframe 2", "time:", 2),
        ("camera.toml", camera_toml, "camera keyframe 1", "time =", 1),
    ];
    for (file, text, names, key, nth) in cases {
        let (code, err) = check_bad(file, &text);
        assert_eq!(code, 2, "{file}: {err}");
        assert!(
            err.contains(names) && err.contains("must increase"),
            "{file}: {err}"
        );
        let at = text.match_indices(key).nth(nth).unwrap().0;
        let want = place(file, &text, at);
        assert!(err.contains(&want), "{file}: expected {want}: {err}");
    }
}

#[test]
fn duplicate_names_and_missing_copies_point_at_the_name() {
    let curves = format!("{CURVE}\n        {CURVE}");
    let (code, err) = check_bad("dup.ron", &ron_scene("", &curves));
    assert_eq!(code, 2);
    assert!(
        err.contains("used twice") && err.contains("dup.ron:7:"),
        "{err}"
    );
    let curves = format!("{CURVE}\n        (name: \"d\", copy: \"cc\"),");
    let (code, err) = check_bad("copy.ron", &ron_scene("", &curves));
    assert_eq!(code, 2);
    assert!(
        err.contains("'cc', which does not exist") && err.contains("did you mean `c`?"),
        "{err}"
    );
    let (code, err) = check_bad(
        "cycle.ron",
        &ron_scene("", r#"(name: "a", copy: "b"), (name: "b", copy: "a"),"#),
    );
    assert_eq!(code, 2);
    assert!(err.contains("cycle"), "{err}");
}

#[test]
fn negative_duration_and_zero_fps_are_refused_in_toml_too() {
    let toml = |timeline: &str| {
        format!(
            "[timeline]\n{timeline}\n\n[[curves]]\nname = \"c\"\n[[curves.keyframes]]\ntime = 0\np0 = [0, 0]\np1 = [1, 2]\np2 = [2, 0]\n"
        )
    };
    let (code, err) = check_bad("neg.toml", &toml("duration = -1.0"));
    assert_eq!(code, 2);
    assert!(err.contains("neg.toml:2:") && err.contains(">= 0"), "{err}");
    let (code, err) = check_bad("fps.toml", &toml("fps = 0"));
    assert_eq!(code, 2);
    assert!(
        err.contains("fps.toml:2:") && err.contains("positive"),
        "{err}"
    );
    let (code, err) = check_bad("typo.toml", &toml("fsp = 24"));
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `fps`?"), "{err}");
}

#[test]
fn unknown_layout_and_scene_extension_are_refused() {
    let text =
        ron_scene("", CURVE).replace("supersample: 1", "supersample: 1, layout: \"side-by-sid\"");
    let (code, err) = check_bad("layout.ron", &text);
    assert_eq!(code, 2);
    assert!(err.contains("did you mean `side-by-side`?"), "{err}");
    let (code, err) = check_bad("scene.yaml", "curves: []");
    assert_eq!(code, 2);
    assert!(err.contains(".ron or .toml"), "{err}");
}

/// The `file:line:col` of the first occurrence of `needle` in `text` (1-based).
fn position_of(name: &str, text: &str, needle: &str) -> String {
    let at = text.find(needle).expect("the needle is in the text");
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
    format!("{name}:{line}:{col}")
}

#[test]
fn bad_colour_fields_point_at_the_value() {
    let curve = |fields: &str| {
        format!(
            r#"(name: "c", {fields} keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#
        )
    };
    let cases = [
        // A string's position is its first character inside the quotes.
        (
            r##"colour: "#12345","##,
            r##"#12345""##,
            "a colour is #rrggbb, #rgb or a CSS name",
        ),
        (
            r##"color: "reddish","##,
            r#"reddish""#,
            "a colour is #rrggbb, #rgb or a CSS name",
        ),
        ("blend: 0,", "0, keyframes", "blend must lie in (0, 1]"),
        ("blend: 1.5,", "1.5", "blend must lie in (0, 1]"),
        // RON reports a list's length at its closing bracket.
        (
            r##"colours: ["#ff0000"],"##,
            "], keyframes",
            "`colours` takes two colours",
        ),
        (
            r##"colors: ["#ff0000", "#00ff00", "#0000ff"],"##,
            "], keyframes",
            "`colours` takes two colours",
        ),
    ];
    for (fields, value, message) in cases {
        let text = ron_scene("", &curve(fields));
        let (code, err, files) = render_bad("colour.ron", &text, &[]);
        assert_eq!(code, 2, "{fields}: {err}");
        assert!(err.contains(message), "{fields}: {err}");
        let at = position_of("colour.ron", &text, value);
        assert!(err.contains(&at), "{fields}: expected {at} in {err}");
        assert!(files.is_empty());
    }
}

#[test]
fn bad_render_and_canvas_colour_settings_point_at_the_value() {
    let cases = [
        (
            "    render: (density_filter: (max_radius: -1.0)),",
            "-1.0",
            "a density-filter radius must be 0..=256 output pixels, got -1",
        ),
        (
            "    render: (density_filter: (max_radius: 1e308)),",
            "1e308",
            "a density-filter radius must be 0..=256 output pixels, got 1",
        ),
        (
            "    render: (density_filter: (min_radius: 3000)),",
            "3000",
            "a density-filter radius must be 0..=256 output pixels, got 3000",
        ),
        (
            "    render: (density_filter: (max_radius: 2.0, min_radius: 3.0)),",
            "min_radius",
            "min_radius (3) must not exceed max_radius (2)",
        ),
        ("    render: (vibrancy: 1.5),", "1.5", "must lie in [0, 1]"),
        (
            "    canvas: (depth: 12),",
            "12",
            "canvas depth must be 8 or 16",
        ),
    ];
    for (extra, value, message) in cases {
        // A second render/canvas block would be a duplicate field: replace the fixture's.
        let base = ron_scene("", CURVE);
        let text = if extra.contains("render") {
            base.replace(
                "    render: (points: 20000, seed: 3),\n",
                &format!("{extra}\n"),
            )
        } else {
            base.replace(
                "    canvas: (size: (64, 32), supersample: 1),\n",
                &format!("{extra}\n"),
            )
        };
        let (code, err, files) = render_bad("settings.ron", &text, &[]);
        assert_eq!(code, 2, "{extra}: {err}");
        assert!(err.contains(message), "{extra}: {err}");
        let at = position_of("settings.ron", &text, value);
        assert!(err.contains(&at), "{extra}: expected {at} in {err}");
        assert!(files.is_empty());
    }
}

#[test]
fn bad_colour_fields_in_toml_point_at_the_value() {
    let text = "[[curves]]\nname = \"c\"\nblend = 0.0\n\n[[curves.keyframes]]\ntime = 0\n\
                control = [[0, 0], [1, 2], [2, 0]]\n";
    let (code, err, _) = render_bad("blend.toml", text, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("blend must lie in (0, 1]"), "{err}");
    assert!(err.contains("blend.toml:3:9"), "{err}");
}

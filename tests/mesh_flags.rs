//! Mesh-side flags of the conventions issue: `segment --views`, the segment `.json`'s effective
//! parameters and version, bottom-up's default on a tooth and the one-segment hint,
//! `view --background` (CSS names too), the turntable's speed; named colours in scenes.

use crate::util::*;

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn segment_views_and_effective_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = small_molar(dir.path());
    let out = dir.path().join("o");
    let o = run(&[
        "segment",
        &mesh,
        "--method",
        "lloyd",
        "--k",
        "3",
        "--views",
        "top,front,iso",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h, _, _) = decode_png(&out.join("tooth.lloyd-geometric-k3-n10.png"));
    assert_eq!((w, h), (1800, 600), "three views side by side");
    let v = json(&out.join("tooth.lloyd-geometric-k3-n10.json"));
    assert_eq!(v["nimbus_version"], env!("CARGO_PKG_VERSION"));
    let p = &v["parameters"];
    assert_eq!(p["seed"], 0, "{p}");
    assert_eq!(p["iterations"], 10);
    assert_eq!(p["k"], 3);
    assert_eq!(p["distance"], "geometric");
    assert!(p["init"].is_string() && p["centre"].is_string(), "{p}");

    let o = run(&[
        "segment",
        &mesh,
        "--method",
        "watershed",
        "--k",
        "3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&out.join("tooth.watershed-k3.json"));
    assert!(v["parameters"]["smoothing"].is_u64(), "{}", v["parameters"]);
    assert!(v["parameters"]["threshold"].is_f64(), "{}", v["parameters"]);
}

#[test]
fn bottom_up_defaults_to_ten_segments_and_one_segment_gets_a_hint() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = small_molar(dir.path());
    let out = dir.path().join("o");
    let o = run(&[
        "segment",
        &mesh,
        "--method",
        "bottom-up",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("10 segments"));
    assert!(!stderr(&o).contains("hint:"));
    let o = run(&[
        "segment",
        &mesh,
        "--method",
        "bottom-up",
        "--threshold",
        "1.5",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains(": 1 segment in"));
    assert!(
        stderr(&o).contains("hint: the result has one segment"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn view_background_accepts_css_names_and_the_turntable_its_speed() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = small_molar(dir.path());
    let png = dir.path().join("v.png");
    for (colour, rgb) in [("navy", [0, 0, 128]), ("#ff0000", [255, 0, 0])] {
        let o = run(&[
            "view",
            &mesh,
            "-o",
            png.to_str().unwrap(),
            "--size",
            "64x64",
            "--background",
            colour,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let (_, _, c, px) = decode_png(&png);
        assert_eq!(
            &px[..3],
            &rgb,
            "corner pixel with --background {colour} ({c} channels)"
        );
    }
    let o = run(&[
        "view",
        &mesh,
        "-o",
        png.to_str().unwrap(),
        "--background",
        "navvy",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean `navy`?"),
        "{}",
        stderr(&o)
    );

    let gif = dir.path().join("t.gif");
    let o = run(&[
        "view",
        &mesh,
        "-o",
        gif.to_str().unwrap(),
        "--size",
        "32x32",
        "--turntable",
        "4",
        "--turn-seconds",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(gif_delays(&gif), vec![50; 4], "4 frames over 2 s");
}

#[test]
fn scenes_take_css_colour_names_with_did_you_mean() {
    let dir = tempfile::tempdir().unwrap();
    let curve = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
    let text = ron_scene("", curve).replace(
        "supersample: 1)",
        "supersample: 1, background: \"white\", foreground: \"black\")",
    );
    let p = write(dir.path(), "c.ron", &text);
    let out = dir.path().join("o");
    render_ok(&p, &out, "16x8", "2e3", &[]);
    let (_, _, _, px) = decode_png(&out.join("c_00000.png"));
    assert_eq!(&px[..3], &[255, 255, 255], "white background");
    let p = write(
        dir.path(),
        "d.ron",
        &text.replace("\"white\"", "\"whitte\""),
    );
    let o = run(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean `white`?"),
        "{}",
        stderr(&o)
    );
}

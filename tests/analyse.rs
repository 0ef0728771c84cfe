//! `nimbus analyse`: the statistics of pictures and of a scene's frame, as text and JSON.

use crate::util::*;

const STRATUS: &str = r#"(name: "top", keyframes: [(time: 0, p0: (-10, 0), p1: (0, 1), p2: (10, 0))]),
        (name: "bottom", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -4), p2: (10, -3))]),
        (name: "fall", keyframes: [(time: 0, p0: (-10, 0), p1: (0, -1.5), p2: (10, -3))]),
        (name: "rise", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -1.5), p2: (10, 0))]),"#;

#[test]
fn analyse_reports_pictures_and_scene_frames_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(dir.path(), "s.ron", &ron_scene("", STRATUS));
    let out = dir.path().join("o");
    render_ok(&scene, &out, "256x256", "400000", &["--frame", "0"]);
    let png = out.join("s_00000.png");
    let r = run(&["analyse", png.to_str().unwrap(), "--json"]);
    assert!(r.status.success(), "{}", stderr(&r));
    let rows: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let row = &rows[0];
    assert_eq!(row["image"], png.to_str().unwrap());
    for key in ["spectral_slope", "outline_dimension", "fill", "mirror"] {
        assert!(row[key].is_f64(), "{key}: {row}");
    }
    let r2 = row["fit"]["r2"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&r2), "{row}");
    assert_eq!(row["fit"]["range"][0], 4.0);
    // The paper's stratus is its own mirror image.
    assert!(row["mirror"].as_f64().unwrap() > 0.95, "{row}");
    let d = row["outline_dimension"].as_f64().unwrap();
    assert!((1.0..2.0).contains(&d), "{row}");
    // A scene's frame: rendered transparent, its opacity analysed; text output names it.
    let r = run(&[
        "analyse",
        "--scene",
        scene.to_str().unwrap(),
        "--frame",
        "0",
    ]);
    let text = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        text.contains("(frame 0)") && text.contains("spectral slope"),
        "{text}"
    );
    // The charts of one picture; --plot with two is refused.
    let chart = dir.path().join("chart.png");
    let r = run(&[
        "analyse",
        png.to_str().unwrap(),
        "--plot",
        chart.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let (w, h, _, _) = decode_png(&chart);
    assert_eq!((w, h), (840, 320));
    let r = run(&[
        "analyse",
        png.to_str().unwrap(),
        png.to_str().unwrap(),
        "--plot",
        chart.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("--plot draws one picture"));
    // A picture that is not there: exit 2, naming it.
    let r = run(&["analyse", "/nonexistent/cloud.png"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("/nonexistent/cloud.png"));
}

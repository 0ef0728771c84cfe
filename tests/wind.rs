//! `wind`: the shear that leans a cloud, exactly (the pooled IFS conjugated by it), keyframed,
//! checked, and visible in `--points-ply`.

use crate::util::*;

const STRATUS: &str = r#"(name: "top", keyframes: [(time: 0, p0: (-10, 0), p1: (0, 1), p2: (10, 0))]),
        (name: "bottom", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -4), p2: (10, -3))]),
        (name: "fall", keyframes: [(time: 0, p0: (-10, 0), p1: (0, -1.5), p2: (10, -3))]),
        (name: "rise", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -1.5), p2: (10, 0))]),"#;

/// The points of a PLY file written by `--points-ply`.
fn ply_points(path: &std::path::Path) -> Vec<[f32; 3]> {
    let bytes = std::fs::read(path).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    bytes[end..]
        .chunks_exact(15)
        .map(|r| {
            std::array::from_fn(|i| f32::from_le_bytes(r[4 * i..4 * i + 4].try_into().unwrap()))
        })
        .collect()
}

fn points_of(dir: &std::path::Path, name: &str, text: &str) -> Vec<[f32; 3]> {
    let scene = write(dir, name, text);
    let ply = dir.join(format!("{name}.ply"));
    let r = run(&[
        "render",
        scene.to_str().unwrap(),
        "--frame",
        "0",
        "--points-ply",
        ply.to_str().unwrap(),
        "20000",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    ply_points(&ply)
}

#[test]
fn a_wind_leans_the_attractor_by_its_shear_in_the_points_ply() {
    let dir = tempfile::tempdir().unwrap();
    let calm = points_of(dir.path(), "calm.ron", &ron_scene("", STRATUS));
    let s = 0.4f32;
    let windy = points_of(
        dir.path(),
        "windy.ron",
        &ron_scene("    wind: (shear: 0.4),", STRATUS),
    );
    assert_eq!(calm.len(), windy.len());
    // The same walk in the conjugated maps: each point is the sheared calm point, up to the
    // walkers' f32 rounding and warm-up (the cloud is 20 units wide).
    let mut worst = 0f32;
    for (c, w) in calm.iter().zip(&windy) {
        let want = [c[0] + s * c[1], c[1], c[2]];
        let d = (0..3).map(|i| (w[i] - want[i]).abs()).fold(0f32, f32::max);
        worst = worst.max(d);
    }
    assert!(
        worst < 2e-3,
        "worst distance from the sheared point: {worst}"
    );
    // And the cloud really leans: its top (y near 0) moved right of its base (y near -3).
    let mean_x = |pts: &[[f32; 3]], lo: f32, hi: f32| {
        let sel: Vec<f32> = pts
            .iter()
            .filter(|p| p[1] >= lo && p[1] < hi)
            .map(|p| p[0])
            .collect();
        sel.iter().sum::<f32>() / sel.len() as f32
    };
    let lean = mean_x(&windy, -0.5, 1.0) - mean_x(&windy, -4.0, -2.5);
    assert!(lean > 0.8, "lean {lean}");
}

#[test]
fn a_keyframed_wind_rises_from_calm_and_leans_later_frames_more() {
    let dir = tempfile::tempdir().unwrap();
    let text = ron_scene(
        "    timeline: (fps: 2, duration: 1.0),\n    view: (centre: (0, -1.5), width: 30),\n    wind: (keyframes: [(time: 0.0, shear: 0.0), (time: 1.0, shear: 0.8)]),",
        STRATUS,
    );
    let scene = write(dir.path(), "gust.ron", &text);
    let out = dir.path().join("o");
    render_ok(&scene, &out, "64x32", "20000", &[]);
    let frame = |i: usize| decode_png(&out.join(format!("gust_{i:05}.png")));
    // Frame 0 is calm; frames 1 and 2 lean more and more.
    // (A fixed view: a fitted one would fit the leaning frames too.)
    let calm = write(
        dir.path(),
        "calm.ron",
        &ron_scene(
            "    timeline: (fps: 2, duration: 1.0),\n    view: (centre: (0, -1.5), width: 30),",
            STRATUS,
        ),
    );
    let calm_out = dir.path().join("c");
    render_ok(&calm, &calm_out, "64x32", "20000", &[]);
    assert_eq!(frame(0).3, decode_png(&calm_out.join("calm_00000.png")).3);
    assert_ne!(frame(1).3, frame(0).3);
    assert_ne!(frame(2).3, frame(1).3);
}

#[test]
fn bad_wind_fields_are_located_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for (wind, says) in [
        ("shear: 200", "wind.shear must lie in [-100, 100]"),
        ("time: 1", "belongs in a keyframe"),
        ("gust: 1", "gust"),
        (
            "keyframes: [(time: 2, shear: 1), (time: 1, shear: 0)]",
            "keyframe times must increase",
        ),
    ] {
        let scene = write(
            dir.path(),
            "w.ron",
            &ron_scene(&format!("    wind: ({wind}),"), STRATUS),
        );
        let r = run(&["check", scene.to_str().unwrap()]);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{wind}: {err}");
        assert!(err.contains(says), "{wind}: {err}");
        assert!(err.contains("w.ron:4:"), "{wind}: {err}");
    }
}

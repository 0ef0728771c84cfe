//! `scatter` on a curve: seeded, jittered copies beside it (turbulence), coherent over time,
//! sharing the curve's weight, counted by `check`.

use crate::util::*;
use nimbus::geom::QuadBezier;

const SCATTERED: &str = r#"(name: "top", scatter: (copies: 3, jitter: 0.4, seed: 7), keyframes: [
            (time: 0, p0: (-10, 0), p1: (0, 1), p2: (10, 0)),
            (time: 2, p0: (-9, 1), p1: (0, 3), p2: (9, 1), jitter: 0.8),
        ]),
        (name: "bottom", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -4), p2: (10, -3))]),
        (name: "fall", keyframes: [(time: 0, p0: (-10, 0), p1: (0, -1.5), p2: (10, -3))]),
        (name: "rise", keyframes: [(time: 0, p0: (-10, -3), p1: (0, -1.5), p2: (10, 0))]),"#;

fn scene(dir: &std::path::Path) -> nimbus::scene::Scene {
    let path = write(dir, "s.ron", &ron_scene("", SCATTERED));
    nimbus::scene::load_scene(&path).unwrap()
}

#[test]
fn copies_sit_within_the_jitter_of_their_curve_and_move_smoothly_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let at = |t: f64| nimbus::pipeline::curves_at::<QuadBezier>(&scene, t).0;
    let (c0, c1, c2) = (at(0.0), at(1.0), at(1.0 + 1e-4));
    // The original, then its 3 copies, then the other three curves.
    assert_eq!(c0.len(), 7);
    let names: Vec<&str> = c0.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names[..4], ["top", "top~1", "top~2", "top~3"]);
    // Weights: the curve's 1 shared by it and its copies.
    assert!(c0[..4].iter().all(|c| (c.weight - 0.25).abs() < 1e-12));
    assert_eq!(c0[4].weight, 1.0);
    for k in 1..4 {
        let off = |c: &[nimbus::geom::CurveSpec]| -> Vec<glam::DVec2> {
            let (o, p) = (c[0].curve.points(), c[k].curve.points());
            (0..3).map(|i| p[i] - o[i]).collect()
        };
        let (a, b) = (off(&c0), off(&c1));
        for i in 0..3 {
            // Within the jitter (0.4 at t = 0, halfway to 0.8 at t = 1), and the same direction
            // scaled by the jitter: a copy does not jump between frames.
            assert!(a[i].length() <= 0.4 + 1e-12 && b[i].length() <= 0.6 + 1e-12);
            assert!(
                (b[i] - a[i] * 1.5).length() < 1e-9,
                "copy {k} point {i}: {} {}",
                a[i],
                b[i]
            );
        }
        let step = (0..3)
            .map(|i| (c2[k].curve.points()[i] - c1[k].curve.points()[i]).length())
            .fold(0.0, f64::max);
        assert!(step < 1e-3, "copy {k} moved {step} in 0.1 ms");
    }
    // The seed decides the copies; another seed gives other ones.
    let other = write(
        dir.path(),
        "o.ron",
        &ron_scene("", &SCATTERED.replace("seed: 7", "seed: 8")),
    );
    let other = nimbus::scene::load_scene(&other).unwrap();
    let o = nimbus::pipeline::curves_at::<QuadBezier>(&other, 0.0).0;
    assert_ne!(o[1].curve.points(), c0[1].curve.points());
    assert_eq!(o[0].curve.points(), c0[0].curve.points());
}

#[test]
fn check_counts_the_copies_maps_and_a_scattered_scene_renders() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.ron", &ron_scene("", SCATTERED));
    let r = run(&["check", path.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&r.stdout).into_owned();
    assert!(r.status.success(), "{}", stderr(&r));
    // 4 curves, 3 copies: 14 maps.
    assert!(out.contains("4 curves (14 maps per frame)"), "{out}");
    let o = dir.path().join("o");
    render_ok(&path, &o, "64x32", "20000", &["--frame", "0"]);
    assert!(o.join("s_00000.png").exists());
}

#[test]
fn bad_scatter_fields_are_located_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let base = r#"(name: "c", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"#;
    for (curve, says) in [
        (
            base.replace("(name: \"c\",", "(name: \"c\", scatter: (copies: 0),"),
            "scatter.copies must be 1..=64",
        ),
        (
            base.replace(
                "(name: \"c\",",
                "(name: \"c\", scatter: (copies: 2, jitter: -1),",
            ),
            "must be a finite number >= 0",
        ),
        (
            base.replace("p2: (2, 0))", "p2: (2, 0), jitter: 0.5)"),
            "needs `scatter: (copies: N)`",
        ),
    ] {
        let path = write(dir.path(), "b.ron", &ron_scene("", &curve));
        let r = run(&["check", path.to_str().unwrap()]);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{curve}: {err}");
        assert!(err.contains(says), "{curve}: {err}");
        assert!(err.contains("b.ron:"), "{curve}: {err}");
    }
}

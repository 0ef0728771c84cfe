//! The colour IFS (issue 13) on shapes whose answer is known: a two-coloured curve at blend 1,
//! two far-apart curves at blend 0.5, linear-light keyframes, the density filter's noise cut,
//! and the bad colour fields.

use std::path::Path;

use glam::DVec2;
use nimbus::geom::{CurveSpec, Ifs, QuadBezier};
use nimbus::pipeline::{Overrides, Silent, curves_at, frame_settings, render_scene_frame};
use nimbus::render::{FrameSettings, NoProgress, ViewWindow, render_frame};
use nimbus::scene::{load_scene, parse_scene};
use nimbus::style::{DensityFilter, Layout, Rgb, ToneMap};

use crate::util::*;

const RED: [f64; 3] = [1.0, 0.0, 0.0];
const BLUE: [f64; 3] = [0.0, 0.0, 1.0];

fn settings(view: ViewWindow, w: u32, h: u32) -> FrameSettings {
    FrameSettings {
        points: 400_000,
        seed: 5,
        tone: ToneMap::default(),
        colour: true,
        ..crate::cloud_core::settings(view, w, h, 2)
    }
}

/// The curve parameter of the curve point nearest to `p` (dense sampling).
fn nearest_t(curve: &QuadBezier, p: DVec2) -> (f64, f64) {
    (0..=2000)
        .map(|i| {
            let t = f64::from(i) / 2000.0;
            (t, curve.eval(t).distance(p))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn blend_one_colours_each_half_of_a_curve_by_its_map() {
    let curve = QuadBezier::new(
        DVec2::new(-4.0, -1.0),
        DVec2::new(1.0, 5.0),
        DVec2::new(4.0, -2.0),
    );
    let mut spec = CurveSpec::new("c", curve, 0.5, RED);
    spec.colours = [RED, BLUE];
    spec.blend = 1.0;
    let ifs = Ifs::pool(std::slice::from_ref(&spec)).unwrap();
    let (w, h) = (200u32, 160u32);
    let view = ViewWindow::fit(DVec2::new(-4.0, -2.0), DVec2::new(4.0, 2.5), 0.05, w, h);
    let s = settings(view, w, h);
    let (img, _) = render_frame(std::slice::from_ref(&spec), &ifs, &s, 0, &NoProgress).unwrap();
    assert_eq!(img.channels(), 3);
    let to_world = view.world_to_pixel(w, h).inverse();
    let (mut red, mut blue) = (0, 0);
    for (i, px) in img.data().chunks_exact(3).enumerate() {
        if px == [0, 0, 0] {
            continue;
        }
        let (x, y) = (i as u32 % w, i as u32 / w);
        let centre = to_world.transform_point2(DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5));
        let (t, _) = nearest_t(&curve, centre);
        // Away from the split point (B(0.5)) a pixel holds points of one half only.
        if t < 0.45 {
            assert!(
                px[0] > 0 && px[1] == 0 && px[2] == 0,
                "({x}, {y}) t = {t:.3}: {px:?}"
            );
            red += 1;
        } else if t > 0.55 {
            assert!(
                px[2] > 0 && px[0] == 0 && px[1] == 0,
                "({x}, {y}) t = {t:.3}: {px:?}"
            );
            blue += 1;
        }
    }
    assert!(red > 100 && blue > 100, "{red} red and {blue} blue pixels");
}

#[test]
fn two_far_curves_keep_mostly_their_own_colours_at_blend_half() {
    let left = QuadBezier::new(
        DVec2::new(-10.0, 0.0),
        DVec2::new(-8.0, 3.0),
        DVec2::new(-6.0, 0.0),
    );
    let right = QuadBezier::new(
        DVec2::new(6.0, 0.0),
        DVec2::new(8.0, 3.0),
        DVec2::new(10.0, 0.0),
    );
    let curves = [
        CurveSpec::new("left", left, 0.5, RED),
        CurveSpec::new("right", right, 0.5, BLUE),
    ];
    let ifs = Ifs::pool(&curves).unwrap();
    let (w, h) = (240u32, 80u32);
    let view = ViewWindow::fit(DVec2::new(-10.5, -1.0), DVec2::new(10.5, 3.0), 0.0, w, h);
    let (img, _) = render_frame(&curves, &ifs, &settings(view, w, h), 0, &NoProgress).unwrap();
    let to_world = view.world_to_pixel(w, h).inverse();
    let pixel = view.size().x / f64::from(w);
    // Per curve: summed red and blue of the lit pixels within two pixels of it.
    let mut sums = [[0u64; 2]; 2];
    for (i, px) in img.data().chunks_exact(3).enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let p = to_world.transform_point2(DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5));
        for (k, c) in [left, right].iter().enumerate() {
            if nearest_t(c, p).1 < 2.0 * pixel {
                sums[k][0] += u64::from(px[0]);
                sums[k][1] += u64::from(px[2]);
            }
        }
    }
    let [[lr, lb], [rr, rb]] = sums;
    assert!(lr > 3 * lb && lr > 1000, "left curve: red {lr}, blue {lb}");
    assert!(rb > 3 * rr && rb > 1000, "right curve: red {rr}, blue {rb}");
    // Blend 0.5 mixes: some of the other colour shows on each side (not a two-colour
    // picture as at blend 1).
    assert!(lb > 0 && rr > 0, "no mixing: {sums:?}");
}

#[test]
fn colour_keyframes_interpolate_in_linear_light() {
    let text = r##"Scene(
    render: (points: 1000),
    curves: [
        (name: "c", keyframes: [
            (time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0), colour: "#000000"),
            (time: 2, colours: ["#ffffff", "#ff0000"]),
        ]),
    ],
)"##;
    let scene = parse_scene(text, Path::new("fade.ron")).unwrap();
    let (curves, _) = curves_at::<nimbus::geom::QuadBezier>(&scene, 1.0);
    // Halfway from black to white is 0.5 in linear light: #bcbcbc in sRGB, not #808080.
    assert_eq!(curves[0].colours[0], [0.5; 3]);
    assert_eq!(Rgb::from_linear(curves[0].colours[0]), Rgb([188; 3]));
    assert_eq!(curves[0].colours[1], [0.5, 0.0, 0.0]);
    assert!(scene.has_colour());
    assert_eq!(curves[0].blend, 0.5);
}

/// The mean absolute difference of two grey images.
fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    let total: u64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| u64::from(x.abs_diff(*y)))
        .sum();
    total as f64 / a.len() as f64
}

/// The stratus's last frame in the cloud layout at 256x256.
fn stratus_frame(points: u64, seed: u64, filter: Option<DensityFilter>) -> Vec<u8> {
    let scene = load_scene(&root().join("scenes/stratus.ron")).unwrap();
    let overrides = Overrides {
        seed: Some(seed),
        points: Some(points),
        size: Some((256, 256)),
        layout: Some(Layout::Cloud),
        ..Overrides::default()
    };
    let mut s = frame_settings(&scene, &overrides).unwrap();
    s.density_filter = filter;
    let last = scene.frame_count() - 1;
    let (img, _) = render_scene_frame(&scene, &s, last, &Silent).unwrap();
    assert_eq!(img.channels(), 1, "the stratus is grey");
    img.into_data()
}

const FILTER: DensityFilter = DensityFilter {
    max_radius: 6.0,
    min_radius: 0.0,
    curve: 0.4,
};

#[test]
fn the_density_filter_cuts_the_noise_of_a_short_render() {
    let plain = mean_abs_diff(
        &stratus_frame(200_000, 3, None),
        &stratus_frame(200_000, 4, None),
    );
    let filtered = mean_abs_diff(
        &stratus_frame(200_000, 3, Some(FILTER)),
        &stratus_frame(200_000, 4, Some(FILTER)),
    );
    eprintln!("seed 3 vs 4 at 2e5 points: {plain:.2} grey levels plain, {filtered:.2} filtered");
    assert!(
        filtered <= 0.7 * plain,
        "seed-to-seed difference {filtered:.2} with the filter, {plain:.2} without"
    );
}

#[test]
fn the_density_filter_leaves_a_converged_render_nearly_unchanged() {
    // 5e7 points: about 5 s in a debug test run on this machine with 2 threads (the kernel is
    // built at opt-level 1 in dev). The mean is over the whole image, as for the noise test;
    // over only the pixels lit in either image it is about 5.5 levels, nearly all of it at the
    // cloud's anti-aliased edge, whose cells are spread by about one subpixel.
    let plain = stratus_frame(50_000_000, 3, None);
    let filtered = stratus_frame(50_000_000, 3, Some(FILTER));
    let d = mean_abs_diff(&plain, &filtered);
    eprintln!("the filter moves a 5e7-point frame by {d:.2} grey levels on average");
    assert!(
        d < 3.0,
        "the filter moves a converged frame by {d:.2} grey levels"
    );
    let lit: Vec<usize> = (0..plain.len()).filter(|&i| plain[i] > 0).collect();
    let unchanged = lit.iter().filter(|&&i| plain[i] == filtered[i]).count();
    // The dense interior keeps its own cells: most lit pixels do not change at all.
    assert!(
        unchanged * 2 > lit.len(),
        "{unchanged} of {} lit pixels unchanged",
        lit.len()
    );
}

#[test]
fn a_one_colour_scene_renders_a_grey_ramp_and_a_transparent_one_rgba() {
    let dir = tempfile::tempdir().unwrap();
    let curve = r##"(name: "c", colour: "#ffffff", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),"##;
    let grey = write(dir.path(), "grey.ron", &ron_scene("", curve));
    render_ok(&grey, &dir.path().join("g"), "64x32", "20000", &[]);
    assert_eq!(decode_png(&dir.path().join("g/grey_00000.png")).2, 1);
    let text = ron_scene("", curve).replace(
        "supersample: 1)",
        "supersample: 1, transparent: true, depth: 16)",
    );
    let clear = write(dir.path(), "clear.ron", &text);
    render_ok(&clear, &dir.path().join("c"), "64x32", "20000", &[]);
    let img = image::open(dir.path().join("c/clear_00000.png")).unwrap();
    assert_eq!(img.color(), image::ColorType::La16);
}

#[test]
fn colour_sums_count_in_the_memory_budget() {
    // 512x256 at supersample 2 with 2 threads: 1024 x 512 cells. Grey needs 4 bytes per cell
    // per worker plus 4 merged (6 MiB); colour 24 per worker plus 4 merged (26 MiB).
    let two = r##"(name: "a", colour: "#ff0000", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),
        (name: "b", colour: "#0000ff", keyframes: [(time: 0, p0: (2, 0), p1: (3, 2), p2: (4, 0))]),"##;
    let dir = tempfile::tempdir().unwrap();
    let grey = two.replace("#0000ff", "#ff0000");
    let flags = [
        "--size",
        "512x256",
        "--iterations",
        "1000",
        "--threads",
        "2",
        "--max-memory",
        "20M",
    ];
    for (name, curves, ok) in [
        ("grey.ron", grey.as_str(), true),
        ("colour.ron", two, false),
    ] {
        let text = ron_scene("", curves).replace("supersample: 1", "supersample: 2");
        let scene = write(dir.path(), name, &text);
        let out = dir.path().join(format!("{name}.out"));
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(&flags);
        let r = run(&args);
        assert_eq!(r.status.success(), ok, "{name}: {}", stderr(&r));
        if !ok {
            assert_eq!(r.status.code(), Some(2));
            assert!(stderr(&r).contains("26.0 MiB"), "{}", stderr(&r));
        }
    }
}

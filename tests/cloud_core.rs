//! The cloud core through the library API: the rendered attractor of one curve is the curve.

use glam::DVec2;
use nimbus::geom::{CurveSpec, Ifs, QuadBezier};
use nimbus::render::{FrameSettings, NoProgress, ViewWindow, render_frame};
use nimbus::style::{Layout, Rgb, ToneMap};

pub fn settings(view: ViewWindow, w: u32, h: u32, threads: usize) -> FrameSettings {
    FrameSettings {
        width: w,
        height: h,
        supersample: 1,
        points: 200_000,
        seed: 4,
        threads,
        warmup: None,
        tone: ToneMap::Points,
        layout: Layout::Cloud,
        view,
        background: Rgb::BLACK,
        foreground: Rgb::WHITE,
        max_memory: 1 << 30,
        vibrancy: 1.0,
        density_filter: None,
        transparent: false,
        depth: 8,
        colour: false,
        rig: None,
        light: None,
        share: nimbus::render::ChunkShare::WHOLE,
    }
}

#[test]
fn every_lit_pixel_of_a_single_curve_lies_on_the_curve() {
    let curve = QuadBezier::new(
        DVec2::new(-4.0, -1.0),
        DVec2::new(1.0, 5.0),
        DVec2::new(4.0, -2.0),
    );
    let spec = CurveSpec::new("c", curve, 0.4, [1.0; 3]);
    let ifs = Ifs::pool(std::slice::from_ref(&spec)).unwrap();
    let (w, h) = (200u32, 160u32);
    let view = ViewWindow::fit(DVec2::new(-4.0, -2.0), DVec2::new(4.0, 2.0), 0.05, w, h);
    let (img, stats) = render_frame(
        std::slice::from_ref(&spec),
        &ifs,
        &settings(view, w, h, 2),
        0,
        &NoProgress,
    )
    .unwrap();
    assert_eq!(img.channels(), 1);
    assert!(
        stats.lit_pixels > 200,
        "only {} pixels lit",
        stats.lit_pixels
    );
    let pixel = view.size().x / f64::from(w);
    let to_world = view.world_to_pixel(w, h).inverse();
    for y in 0..h {
        for x in 0..w {
            if img.data()[(y * w + x) as usize] > 0 {
                let centre =
                    to_world.transform_point2(DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5));
                // A point inside the pixel is on the curve: the centre is within half a diagonal.
                let d = curve.distance_to(centre);
                assert!(
                    d <= pixel * 0.75,
                    "pixel ({x}, {y}) is {:.2} pixels from the curve",
                    d / pixel
                );
            }
        }
    }
    // And the curve is drawn along its whole length: its samples fall on lit pixels.
    let to_px = view.world_to_pixel(w, h);
    let lit = (0..=100)
        .filter(|i| {
            let p = to_px.transform_point2(curve.eval(f64::from(*i) / 100.0));
            let (x, y) = ((p.x as u32).min(w - 1), (p.y as u32).min(h - 1));
            img.data()[(y * w + x) as usize] > 0
        })
        .count();
    assert!(lit >= 98, "only {lit}/101 curve samples lit");
}

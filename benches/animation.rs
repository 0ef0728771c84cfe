//! Whole-render benchmark: the bundled stratus as a 512x512 GIF at 2e6 points per frame, and a
//! 1024x1024 still at 2e7 points, with 1 and 2 threads; wall time and its breakdown.
//!
//! Then the colour GIF's quantisation (issue 13): NeuQuant palettes and index mapping of
//! 512x512 frames of the bundled sunset, per frame, with and without dithering (target: at most
//! 40 ms per frame), and the sunset as a 512x512 colour GIF end to end.
//!
//! Run: `cargo bench --bench animation` (`-- --quantise` for the quantisation part only).

use std::path::Path;
use std::time::Instant;

use nimbus::output::PngCompression;
use nimbus::pipeline::{
    FrameSelection, OutputOptions, Overrides, Silent, frame_settings, render_animation,
};

/// One benchmark case: name, size, points, frames, write PNGs, write a GIF.
type Case = (&'static str, (u32, u32), u64, FrameSelection, bool, bool);

fn main() {
    if !std::env::args().any(|a| a == "--quantise") {
        stratus();
    }
    quantisation();
}

/// Milliseconds per call of `f`, the median of `runs`.
fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

fn quantisation() {
    let scene = nimbus::scene::load_scene(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/sunset.ron"
    )))
    .expect("bundled scene");
    let overrides = Overrides {
        points: Some(2_000_000),
        size: Some((512, 512)),
        threads: Some(1),
        layout: Some(nimbus::style::Layout::Cloud),
        ..Overrides::default()
    };
    let settings = frame_settings(&scene, &overrides).expect("settings");
    println!("\ncolour GIF quantisation, sunset.ron frames at 512x512 (median of 9 runs)");
    println!(
        "{:<6} {:>6} {:>7} {:>12}",
        "frame", "speed", "dither", "ms/frame"
    );
    for frame in [48, 144] {
        let (image, _) =
            nimbus::pipeline::render_scene_frame(&scene, &settings, frame, &Silent).expect("frame");
        assert_eq!(image.channels, 3, "a colour frame");
        for speed in [10, 30] {
            for dither in [false, true] {
                let ms = median_ms(9, || {
                    let q = nimbus::output::quantise::quantise(&image.data, 512, speed, dither);
                    std::hint::black_box(q);
                });
                println!("{frame:<6} {speed:>6} {dither:>7} {ms:>12.1}");
            }
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let overrides = Overrides {
        points: Some(1_000_000),
        size: Some((512, 512)),
        threads: Some(2),
        ..Overrides::default()
    };
    let settings = frame_settings(&scene, &overrides).expect("settings");
    let out = OutputOptions::new(dir.path(), false, true, PngCompression::Fast);
    let r =
        render_animation(&scene, &settings, FrameSelection::All, &out, &Silent).expect("render");
    let frames = scene.frame_count() as f64;
    println!(
        "sunset GIF 512x512, {} frames at 1e6 points, 2 threads: wall {:.2} s, chaos {:.2} s, \
         tone {:.2} s, encode {:.2} s ({:.1} ms per frame, quantisation included)",
        scene.frame_count(),
        r.wall.as_secs_f64(),
        r.chaos.as_secs_f64(),
        r.tone.as_secs_f64(),
        r.encode.as_secs_f64(),
        r.encode.as_secs_f64() * 1e3 / frames
    );
}

fn stratus() {
    let scene = nimbus::scene::load_scene(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/stratus.ron"
    )))
    .expect("bundled scene");
    let dir = tempfile::tempdir().expect("temp dir");
    println!(
        "stratus.ron ({} frames), outputs in a temporary directory",
        scene.frame_count()
    );
    println!(
        "{:<34} {:>7} {:>8} {:>9} {:>8} {:>9} {:>8}",
        "case", "threads", "wall s", "chaos s", "tone s", "encode s", "wall/chaos"
    );
    let cases: [Case; 2] = [
        (
            "GIF 512x512, 2e6 points/frame",
            (512, 512),
            2_000_000,
            FrameSelection::All,
            false,
            true,
        ),
        (
            "still 1024x1024, 2e7 points",
            (1024, 1024),
            20_000_000,
            FrameSelection::single(96),
            true,
            false,
        ),
    ];
    for (name, size, points, selection, png, gif) in cases {
        for threads in [1usize, 2] {
            let overrides = Overrides {
                points: Some(points),
                size: Some(size),
                threads: Some(threads),
                ..Overrides::default()
            };
            let t = Instant::now();
            let settings = frame_settings(&scene, &overrides).expect("settings");
            let fit = t.elapsed().as_secs_f64();
            let out = OutputOptions::new(dir.path(), png, gif, PngCompression::Small);
            let r = render_animation(&scene, &settings, selection, &out, &Silent).expect("render");
            let wall = r.wall.as_secs_f64();
            let chaos = r.chaos.as_secs_f64();
            println!(
                "{:<34} {:>7} {:>8.2} {:>9.2} {:>8.2} {:>9.2} {:>8.2}{}",
                name,
                threads,
                wall,
                chaos,
                r.tone.as_secs_f64(),
                r.encode.as_secs_f64(),
                wall / chaos.max(1e-9),
                if r.frames_in_parallel {
                    "  (frames in parallel; chaos is summed CPU time)"
                } else {
                    ""
                }
            );
            if threads == 1 {
                println!("{:<34} view fit pre-pass {:.3} s", "", fit);
            }
        }
    }
}

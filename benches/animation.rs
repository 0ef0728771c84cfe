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

/// CPU seconds (user + system) of the calling thread, from `/proc/thread-self/stat` (10 ms
/// ticks): on a shared machine wall time measures the other processes too.
fn thread_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// Milliseconds per call of `f` over `runs` calls: (wall median, thread CPU mean).
fn per_call_ms(runs: usize, mut f: impl FnMut()) -> (f64, f64) {
    let cpu0 = thread_cpu_seconds();
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let cpu = (thread_cpu_seconds() - cpu0) * 1e3 / runs as f64;
    times.sort_by(f64::total_cmp);
    (times[runs / 2], cpu)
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
    println!("\ncolour GIF quantisation, sunset.ron frames at 512x512 (20 runs each)");
    println!(
        "{:<6} {:>6} {:>7} {:>16} {:>15}",
        "frame", "speed", "dither", "wall ms (median)", "CPU ms (mean)"
    );
    for frame in [48, 144] {
        let (image, _) =
            nimbus::pipeline::render_scene_frame(&scene, &settings, frame, &Silent).expect("frame");
        assert_eq!(image.channels(), 3, "a colour frame");
        for speed in [10, 30] {
            for dither in [false, true] {
                let (wall, cpu) = per_call_ms(20, || {
                    let q = nimbus::output::quantise(image.data(), 512, speed, dither);
                    std::hint::black_box(q);
                });
                println!("{frame:<6} {speed:>6} {dither:>7} {wall:>16.1} {cpu:>15.1}");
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

//! Whole-render benchmark: the bundled stratus as a 512x512 GIF at 2e6 points per frame, and a
//! 1024x1024 still at 2e7 points, with 1 and 2 threads; wall time and its breakdown.
//!
//! Run: `cargo bench --bench animation`.

use std::path::Path;
use std::time::Instant;

use nimbus::output::PngCompression;
use nimbus::pipeline::{
    FrameSelection, OutputOptions, Overrides, Silent, frame_settings, render_animation,
};

/// One benchmark case: name, size, points, frames, write PNGs, write a GIF.
type Case = (&'static str, (u32, u32), u64, FrameSelection, bool, bool);

fn main() {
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

//! Builds a small animated scene in code through the library API (no scene file) and renders
//! its middle frame to `example_00NNN.png` in the directory given as the first argument
//! (default: the current directory).
//!
//! `cargo run --release --example build_scene -- out`

use std::path::PathBuf;

use glam::DVec3;
use nimbus::output::PngCompression;
use nimbus::pipeline::{
    FrameSelection, OutputOptions, Overrides, Silent, frame_settings, render_animation,
};
use nimbus::scene::{CanvasSpec, CurveTrack, RenderSpec, Scene, Timing, ViewSpec};
use nimbus::style::{Layout, Rgb, ToneMap};
use nimbus::timeline::{CurveState, Ease, Track};

fn state(p0: (f64, f64), p1: (f64, f64), p2: (f64, f64)) -> CurveState {
    CurveState {
        points: [p0, p1, p2, (0.0, 0.0)].map(|(x, y)| DVec3::new(x, y, 0.0)),
        u: 0.5,
        // The foreground's colour: a one-colour cloud.
        colours: [FOREGROUND.to_linear(); 2],
    }
}

const FOREGROUND: Rgb = Rgb([240, 244, 255]);

fn main() -> Result<(), nimbus::Error> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let flat = state((-6.0, 0.0), (0.0, 0.0), (6.0, 0.0));
    let arch = |up: f64| {
        Track::new(vec![
            (0.0, flat, Ease::Linear),
            (
                2.0,
                state((-6.0, 0.0), (0.0, up), (6.0, 0.0)),
                Ease::EaseInOut,
            ),
        ])
    };
    let cross = |from: f64| {
        Track::new(vec![
            (
                0.0,
                state((-6.0 * from, 0.0), (0.0, 0.0), (6.0 * from, 0.0)),
                Ease::Linear,
            ),
            (
                2.0,
                state((-5.0 * from, 0.0), (0.0, 1.5), (5.0 * from, 3.0)),
                Ease::EaseInOut,
            ),
        ])
    };
    let curve = |name: &str, track: Track| CurveTrack {
        name: name.into(),
        weight: 1.0,
        blend: 0.5,
        cubic: false,
        track,
        scatter: None,
    };
    let scene = Scene::new(
        PathBuf::from("example.ron"),
        CanvasSpec {
            width: 800,
            height: 300,
            background: Rgb([8, 16, 40]),
            foreground: FOREGROUND,
            supersample: 2,
            layout: Layout::SideBySide,
            transparent: false,
            depth: 8,
        },
        ViewSpec::Auto { margin: 0.05 },
        RenderSpec {
            points: 1_000_000,
            seed: 7,
            tone: ToneMap::default(),
            warmup: None,
            vibrancy: 1.0,
            density_filter: None,
        },
        Timing {
            fps: 12.0,
            duration: 2.0,
        },
        vec![
            curve("dome", arch(4.0)),
            curve("base", arch(-0.8)),
            curve("cross-a", cross(1.0)),
            curve("cross-b", cross(-1.0)),
        ],
    )?;
    let settings = frame_settings(&scene, &Overrides::default())?;
    let middle = scene.frame_count() / 2;
    let report = render_animation(
        &scene,
        &settings,
        FrameSelection::single(middle),
        &OutputOptions::new(out, true, false, PngCompression::Fast),
        &Silent,
    )?;
    for f in &report.frames {
        println!("wrote {}", f.display());
    }
    Ok(())
}

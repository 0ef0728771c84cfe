//! The statistics of the bundled lit clouds against real clouds' (issue 23, docs/clouds.md):
//! the final frame of each lit scene rendered at 1024 x 1024 with `canvas.transparent`, its
//! opacity analysed as `nimbus analyse` does: spectral slope (target -5/3 +- 0.25), outline
//! dimension (1.35 +- 0.1) and mirror score (<= 0.95).
//!
//! Run: `cargo bench --bench clouds` (about a minute on two cores). It prints one row per
//! scene and whether each figure is in its target; it exits non-zero when one is not.

use std::path::Path;

use nimbus::pipeline::{Overrides, Silent, frame_settings, render_scene_frame};
use nimbus::render::analyse::{Field2, mirror, outline_dimension, spectral_slope};

const SCENES: [&str; 5] = [
    "scenes/stratus-lit.ron",
    "scenes/cumulonimbus-lit.ron",
    "scenes/lenticular-lit.toml",
    "scenes/sunset-lit.ron",
    "scenes/cumulus-3d-lit.ron",
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!(
        "{:<30} {:>8} {:>8} {:>8}  (targets: slope -1.67 +- 0.25, outline 1.35 +- 0.1, mirror <= 0.95)",
        "scene (final frame, 1024²)", "slope", "outline", "mirror"
    );
    let mut all = true;
    for name in SCENES {
        let scene = nimbus::scene::load_scene(&root.join(name)).expect("a bundled scene loads");
        let overrides = Overrides {
            size: Some((1024, 1024)),
            ..Overrides::default()
        };
        let mut settings = frame_settings(&scene, &overrides).expect("settings");
        settings.transparent = true;
        let last = scene.frame_count() - 1;
        let (image, _) = render_scene_frame(&scene, &settings, last, &Silent).expect("renders");
        let samples = image.png().expect("a transparent frame has alpha");
        let shift = if samples.bits == 16 { 8 } else { 0 };
        let bytes: Vec<u8> = samples.data.iter().map(|&v| (v >> shift) as u8).collect();
        let field = Field2::of_image(
            image.width() as usize,
            image.height() as usize,
            samples.channels,
            &bytes,
        );
        let (slope, outline, mirror) = (
            spectral_slope(&field).slope,
            outline_dimension(&field).slope,
            mirror(&field),
        );
        let ok =
            (slope + 5.0 / 3.0).abs() <= 0.25 && (outline - 1.35).abs() <= 0.1 && mirror <= 0.95;
        all &= ok;
        println!(
            "{name:<30} {slope:>8.2} {outline:>8.2} {mirror:>8.2}  {}",
            if ok { "in target" } else { "OUT OF TARGET" }
        );
    }
    if !all {
        std::process::exit(1);
    }
}

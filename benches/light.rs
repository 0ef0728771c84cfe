//! Lit frames against unlit ones, whole `nimbus render` processes, measured alternately in one
//! run (issue 22's targets):
//!
//! - a lit 512² frame of `scenes/cumulus-3d-lit.ron` from 1e7 points on a 256-voxel volume
//!   costs at most 2x the CPU of the same scene's unlit 1024² frame at 1e8 points (supersample
//!   1, one thread each);
//! - two threads render the lit frame >= 1.7x as fast (wall) as one;
//! - the watch's quick preview of it (a tenth of the points, half the voxels, a ray every two
//!   pixels), from parsing the saved scene to the image, takes <= 250 ms.
//!
//! Run: `cargo bench --bench light` (`-- --quick`: one run of each instead of three). CPU is
//! the children's user + system time from `/proc/self/stat`, so the ratio holds on a shared
//! machine; the wall-clock speed-up needs a quiet one (the load is printed).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

#[path = "common/children.rs"]
mod children;
use children::children_cpu;

/// One `nimbus render` of frame 48: (CPU seconds, wall seconds).
fn render(scene: &Path, out: &Path, size: &str, points: &str, threads: &str) -> (f64, f64) {
    let (c0, t0) = (children_cpu(), Instant::now());
    let status = Command::new(env!("CARGO_BIN_EXE_nimbus"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .args([
            "--frame",
            "48",
            "--size",
            size,
            "--iterations",
            points,
            "--threads",
            threads,
        ])
        .args(["--compression", "fast", "-q"])
        .status()
        .expect("run nimbus");
    assert!(status.success(), "nimbus render {} failed", scene.display());
    (children_cpu() - c0, t0.elapsed().as_secs_f64())
}

/// The watch's quick preview of frame 48 at 512², in process as the watch draws it after a save
/// (the scene parsed and its settings resolved, then a tenth of the points on a volume half as
/// fine, a ray every two pixels, two threads): wall seconds from the save's parse to the image.
fn quick_preview(scene: &Path) -> f64 {
    use nimbus::pipeline::{Overrides, Silent, frame_settings, render_scene_frame};
    let t0 = Instant::now();
    let scene = nimbus::scene::load_scene(scene).expect("the lit scene loads");
    let overrides = Overrides {
        size: Some((512, 512)),
        points: Some(10_000_000),
        threads: Some(2),
        ..Overrides::default()
    };
    let full = frame_settings(&scene, &overrides).expect("settings");
    let quick = nimbus::render::FrameSettings {
        points: full.points / 10,
        light: full.light.as_ref().map(|l| l.coarser(l.volume / 2)),
        ..full
    };
    render_scene_frame(&scene, &quick, 48, &Silent).expect("the preview renders");
    t0.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let runs = if quick { 1 } else { 3 };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/cumulus-3d-lit.ron")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // The bundled lit scene at 256 voxels, its coarse preview, and the same scene unlit.
    let lit = dir.path().join("lit.ron");
    std::fs::write(&lit, text.replacen("volume: 448", "volume: 256", 1)).unwrap();
    let preview = dir.path().join("preview.ron");
    std::fs::write(&preview, text.replacen("volume: 448", "volume: 128", 1)).unwrap();
    let start = text.find("    light: (").unwrap();
    let end = start + text[start..].find("\n    ),\n").unwrap() + "\n    ),\n".len();
    let unlit = dir.path().join("unlit.ron");
    std::fs::write(&unlit, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let out = dir.path().join("out");
    println!("load before: {}", load());
    let (mut lit_cpu, mut lit_wall, mut unlit_cpu, mut two_wall, mut quick_wall) =
        (vec![], vec![], vec![], vec![], vec![]);
    for _ in 0..runs {
        let (c, w) = render(&lit, &out, "512x512", "1e7", "1");
        lit_cpu.push(c);
        lit_wall.push(w);
        unlit_cpu.push(render(&unlit, &out, "1024x1024", "1e8", "1").0);
        two_wall.push(render(&lit, &out, "512x512", "1e7", "2").1);
        quick_wall.push(quick_preview(&lit));
    }
    let (lc, uc) = (median(lit_cpu), median(unlit_cpu));
    let (w1, w2) = (median(lit_wall), median(two_wall));
    println!("lit 512², 1e7 points, 256 voxels, 1 thread: {lc:.2} s CPU, {w1:.2} s wall");
    println!("unlit 1024², 1e8 points, 1 thread:          {uc:.2} s CPU");
    println!("lit / unlit CPU: {:.2} (target <= 2)", lc / uc);
    println!(
        "lit, 2 threads: {w2:.2} s wall: {:.2}x one thread (target >= 1.7)",
        w1 / w2
    );
    println!(
        "watch's quick preview (1e6 points, 128 voxels, a ray per 2 pixels, 2 threads, parse to image): {:.0} ms (target <= 250)",
        median(quick_wall) * 1e3
    );
    println!("load after: {}", load());
}

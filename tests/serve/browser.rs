//! The page in a real browser: headless Chromium (Debian's `chromium`) loads it, and its
//! screenshot shows the cloud's lit pixels where the preview has them; after an edit a second
//! screenshot differs; after a broken save the overlay's text is in the DOM. Without Chromium
//! the test says so and passes, except in CI (`CI` set), where it must run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use super::*;
use crate::util::*;
use crate::watch::save_by_rename;

/// The browser: `NIMBUS_CHROMIUM`, or `chromium` / `chromium-browser` on the PATH.
pub(super) fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("NIMBUS_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|n| dir.join(n)))
        .find(|p| p.is_file())
}

pub(super) fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

/// Headless Chromium as root on a closed network (its background connections would be refused).
pub(super) const CHROMIUM_FLAGS: [&str; 10] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--window-size=900,600",
];

/// Runs headless Chromium on `url` with `args` (bounded to 60 s) and returns its output.
fn run_chromium(bin: &Path, args: &[&str], url: &str) -> Output {
    let profile = tempfile::tempdir().unwrap();
    let mut child = Command::new(bin)
        .args(CHROMIUM_FLAGS)
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("chromium did not finish within 60 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

/// A screenshot of the page as (width, height, luminance per pixel).
fn screenshot(bin: &Path, url: &str, dir: &Path, name: &str) -> (u32, u32, Vec<u8>) {
    let file = dir.join(name);
    let out = run_chromium(bin, &[&format!("--screenshot={}", file.display())], url);
    assert!(
        file.is_file(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    luminance(&decode_png(&file))
}

fn luminance((w, h, channels, px): &(u32, u32, usize, Vec<u8>)) -> (u32, u32, Vec<u8>) {
    let lum = px
        .chunks(*channels)
        .map(|p| {
            if *channels >= 3 {
                ((u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])) / 3) as u8
            } else {
                p[0]
            }
        })
        .collect();
    (*w, *h, lum)
}

/// The rectangle where the picture is drawn: the bounding box of pure black pixels (the cloud's
/// background; nothing of the page itself is pure black).
fn picture_rect(shot: &(u32, u32, Vec<u8>)) -> (u32, u32, u32, u32) {
    let (w, _, lum) = shot;
    let black: Vec<(u32, u32)> = lum
        .iter()
        .enumerate()
        .filter(|(_, v)| **v == 0)
        .map(|(i, _)| (i as u32 % w, i as u32 / w))
        .collect();
    assert!(!black.is_empty(), "no picture in the screenshot");
    let x0 = black.iter().map(|p| p.0).min().unwrap();
    let x1 = black.iter().map(|p| p.0).max().unwrap() + 1;
    let y0 = black.iter().map(|p| p.1).min().unwrap();
    let y1 = black.iter().map(|p| p.1).max().unwrap() + 1;
    (x0, y0, x1, y1)
}

/// Mean luminance of a grid of cells over a rectangle of an image.
fn cells(img: &(u32, u32, Vec<u8>), rect: (u32, u32, u32, u32), grid: (u32, u32)) -> Vec<f64> {
    let (w, _, lum) = img;
    let (x0, y0, x1, y1) = rect;
    let mut out = Vec::new();
    for gy in 0..grid.1 {
        for gx in 0..grid.0 {
            let cx0 = x0 + (x1 - x0) * gx / grid.0;
            let cx1 = x0 + (x1 - x0) * (gx + 1) / grid.0;
            let cy0 = y0 + (y1 - y0) * gy / grid.1;
            let cy1 = y0 + (y1 - y0) * (gy + 1) / grid.1;
            let (mut sum, mut n) = (0.0, 0.0_f64);
            for y in cy0..cy1 {
                for x in cx0..cx1 {
                    sum += f64::from(lum[(y * w + x) as usize]);
                    n += 1.0;
                }
            }
            out.push(sum / n.max(1.0));
        }
    }
    out
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt().max(1e-12)
}

/// The screenshot shows the preview: bright where it is bright, dark where it is dark.
fn assert_shows(shot: &(u32, u32, Vec<u8>), png: &[u8], dir: &Path) {
    let file = dir.join("expected.png");
    std::fs::write(&file, png).unwrap();
    let expected = luminance(&decode_png(&file));
    let grid = (16, 8);
    let want = cells(&expected, (0, 0, expected.0, expected.1), grid);
    let got = cells(shot, picture_rect(shot), grid);
    let r = correlation(&want, &got);
    assert!(
        r > 0.9,
        "screenshot and preview disagree (correlation {r:.3})"
    );
    for (w, g) in want.iter().zip(&got) {
        if *w < 1.0 {
            assert!(
                *g < 8.0,
                "lit pixels in the screenshot where the preview is dark"
            );
        }
    }
    assert!(
        got.iter().cloned().fold(0.0, f64::max) > 40.0,
        "no lit pixels in the screenshot"
    );
}

#[test]
fn headless_chromium_shows_the_cloud_its_changes_and_the_error_overlay() {
    let Some(bin) = chromium() else {
        assert!(
            !in_ci(),
            "CI is set but no chromium was found (NIMBUS_CHROMIUM or PATH)"
        );
        eprintln!("SKIPPED serve::browser: no chromium on the PATH (apt-get install chromium)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let text = |p1: &str| {
        animated_scene(1, (240, 120))
            .replace("points: 20000", "points: 400000")
            .replace("p1: (1, 2)", p1)
    };
    let scene = write(dir.path(), "browser.ron", &text("p1: (1, 2)"));
    let (w, base) = serve(&scene, &dir.path().join("out"), &[]);
    let events = Events::connect(&base);
    let v1 = events.preview_after(0, "full");
    let page = format!("{base}/");

    let first = screenshot(&bin, &page, dir.path(), "first.png");
    assert_shows(&first, &get(&format!("{base}/preview.png")).2, dir.path());

    save_by_rename(&scene, &text("p1: (1, -2.5)"));
    events.preview_after(v1, "full");
    let second = screenshot(&bin, &page, dir.path(), "second.png");
    assert_shows(&second, &get(&format!("{base}/preview.png")).2, dir.path());
    let changed = first
        .2
        .iter()
        .zip(&second.2)
        .filter(|(a, b)| a.abs_diff(**b) > 40)
        .count();
    assert!(
        changed > 500,
        "the second screenshot barely changed ({changed} pixels)"
    );

    let broken = text("p1: (1, 2) oops");
    std::fs::write(&scene, &broken).unwrap();
    events.wait_for("the error event", |e| e["kind"] == "error");
    let dom = run_chromium(&bin, &["--dump-dom"], &page);
    let dom = String::from_utf8_lossy(&dom.stdout);
    let (line, col) = line_col_of(&broken, "oops");
    assert!(
        dom.contains(r#"<div id="error" class="">"#),
        "the overlay is hidden:\n{dom}"
    );
    assert!(dom.contains(&format!("line {line}, column {col}")), "{dom}");
    assert!(dom.contains("Expected comma"), "{dom}");
    w.interrupt();
}

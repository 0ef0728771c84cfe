//! What several subcommands share: the rendering flags, their parsers and the progress bar.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use nimbus::output::PngCompression;
use nimbus::pipeline::{Overrides, Reporter};
use nimbus::render::{FrameStats, Progress};

/// Rendering flags shared by `render` and `watch`; they override the scene's values.
#[derive(Debug, Args, Clone)]
pub(crate) struct CommonArgs {
    /// Random seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Chaos-game points per frame (accepts 2e6).
    #[arg(long, value_parser = parse_count)]
    iterations: Option<u64>,
    /// Worker threads (default: all cores). The pixels do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Output image size, WxH (the whole image, both panels in side-by-side layout).
    #[arg(long, value_parser = parse_canvas_size)]
    size: Option<(u32, u32)>,
    /// Histogram memory budget (e.g. 8G, 512M).
    #[arg(long, value_parser = parse_bytes)]
    max_memory: Option<u64>,
    /// Disk budget for the outputs (e.g. 64G).
    #[arg(long, value_parser = parse_bytes)]
    pub(crate) max_disk: Option<u64>,
}

impl CommonArgs {
    /// The overrides these flags make.
    pub(crate) fn overrides(&self) -> Overrides {
        Overrides {
            seed: self.seed,
            points: self.iterations,
            size: self.size,
            threads: self.threads,
            max_memory: self.max_memory,
            layout: None,
        }
    }
}

pub(crate) fn parse_compression(s: &str) -> Result<PngCompression, String> {
    match s {
        "fast" => Ok(PngCompression::Fast),
        "small" => Ok(PngCompression::Small),
        _ => Err(format!("expected `fast` or `small`, got `{s}`")),
    }
}

pub(crate) fn parse_count(s: &str) -> Result<u64, String> {
    let s = s.replace('_', "");
    if let Ok(n) = s.parse::<u64>() {
        return Ok(n);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 1.8e19 => Ok(v as u64),
        _ => Err(format!(
            "expected a whole number of points such as 2000000 or 2e6, got `{s}`"
        )),
    }
}

/// Parses `WxH` with each side in `1..=max`.
pub(crate) fn parse_size(s: &str, max: u32) -> Result<(u32, u32), String> {
    let bad = || format!("expected WxH such as 1024x512, got `{s}`");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(format!("the size must be at least 1x1, got `{s}`"));
    }
    if w > max || h > max {
        return Err(format!("the size must be at most {max}x{max}, got `{s}`"));
    }
    Ok((w, h))
}

/// The `--size` of a cloud render: as large as a scene's canvas may be.
fn parse_canvas_size(s: &str) -> Result<(u32, u32), String> {
    parse_size(s, nimbus::scene::MAX_SIDE)
}

/// Checks a `--time` value.
///
/// # Errors
/// A usage error unless `t` is a finite time >= 0.
pub(crate) fn check_time(t: f64) -> Result<(), nimbus::Error> {
    if t.is_finite() && t >= 0.0 {
        Ok(())
    } else {
        Err(nimbus::Error::Usage(format!(
            "--time must be a time in seconds >= 0, got {t}"
        )))
    }
}

pub(crate) fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (num, mult) = match t.chars().last() {
        Some('K' | 'k') => (&t[..t.len() - 1], 1u64 << 10),
        Some('M' | 'm') => (&t[..t.len() - 1], 1 << 20),
        Some('G' | 'g') => (&t[..t.len() - 1], 1 << 30),
        Some('T' | 't') => (&t[..t.len() - 1], 1 << 40),
        _ => (t, 1),
    };
    let v: f64 = num
        .parse()
        .map_err(|_| format!("expected a size such as 8G or 512M, got `{s}`"))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(format!("expected a positive size, got `{s}`"));
    }
    Ok((v * mult as f64) as u64)
}

/// A progress bar over points, hidden when stderr is not a terminal or CI is set; warnings are
/// printed once each.
pub(crate) struct Bar {
    bar: ProgressBar,
    warned: Mutex<Vec<String>>,
    interrupted: &'static AtomicBool,
}

impl Bar {
    pub(crate) fn new(total_points: u64, interrupted: &'static AtomicBool) -> Bar {
        let hidden = std::env::var_os("CI").is_some()
            || !std::io::IsTerminal::is_terminal(&std::io::stderr());
        let bar = if hidden {
            ProgressBar::with_draw_target(Some(total_points), ProgressDrawTarget::hidden())
        } else {
            ProgressBar::new(total_points)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {percent}% {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Bar {
            bar,
            warned: Mutex::new(Vec::new()),
            interrupted,
        }
    }

    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress for Bar {
    fn advance(&self, points: u64) {
        self.bar.inc(points);
    }
    fn cancelled(&self) -> bool {
        self.interrupted.load(Ordering::Relaxed)
    }
}

impl Reporter for Bar {
    fn warn(&self, message: &str) {
        let mut seen = self.warned.lock().unwrap_or_else(|p| p.into_inner());
        if !seen.iter().any(|m| m == message) {
            self.bar.suspend(|| eprintln!("warning: {message}"));
            seen.push(message.to_string());
        }
    }
    fn frame_done(&self, index: usize, _path: &std::path::Path, stats: &FrameStats) {
        self.bar.set_message(format!(
            "frame {index} ({:.0} ms chaos)",
            stats.chaos.as_secs_f64() * 1e3
        ));
    }
}

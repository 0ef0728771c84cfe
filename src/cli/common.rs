//! What several subcommands share: the rendering flags, their parsers and the progress bar.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::verbosity;
use nimbus::pipeline::{Overrides, Reporter, Warning, WarningLog};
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
        if let Some((_, Some(warning))) = self.threads.map(nimbus::pipeline::cap_threads) {
            eprintln!("warning: {warning}");
        }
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

/// A parser for a choice by name (the library's `named_enum!` types): `--help` lists the names,
/// and a typo gets the library's own message and "did you mean" (the one mechanism for every
/// choice, scene files included).
pub(crate) fn choice<T>(names: &'static [&'static str]) -> Choice<T> {
    Choice {
        names,
        parsed: std::marker::PhantomData,
    }
}

/// See [`choice`].
#[derive(Clone)]
pub(crate) struct Choice<T> {
    names: &'static [&'static str],
    parsed: std::marker::PhantomData<fn() -> T>,
}

impl<T> clap::builder::TypedValueParser for Choice<T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::fmt::Display,
{
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        let text = value.to_string_lossy();
        text.parse::<T>().map_err(|e| {
            let flag = arg.map_or_else(String::new, |a| format!(" for '{a}'"));
            let message = format!("invalid value '{text}'{flag}: {e}\n");
            clap::Error::raw(clap::error::ErrorKind::InvalidValue, message).with_cmd(cmd)
        })
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        let values = self
            .names
            .iter()
            .map(|n| clap::builder::PossibleValue::new(*n));
        Some(Box::new(values))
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
        Err(nimbus::Error::Base(nimbus::Failure::Usage(format!(
            "--time must be a time in seconds >= 0, got {t}"
        ))))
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

/// A progress bar over points with frames done / total and an ETA, hidden with `--quiet`, when
/// stderr is not a terminal or when CI is set; warnings are collected and printed when it
/// finishes, once per (kind, curve) with their time range.
pub(crate) struct Bar {
    bar: ProgressBar,
    frames_total: u64,
    frames_done: AtomicU64,
    warned: Mutex<WarningLog>,
    interrupted: &'static AtomicBool,
}

/// The bar's layout: the message has a fixed width (padded or cut), so the bar itself never
/// changes length as the message changes.
const BAR_TEMPLATE: &str =
    "{spinner} [{elapsed_precise}] {wide_bar} {prefix:>13} ETA {eta:<4} {msg:<24!}";

impl Bar {
    pub(crate) fn new(total_points: u64, frames: u64, interrupted: &'static AtomicBool) -> Bar {
        let hidden = !verbosity::status_on()
            || std::env::var_os("CI").is_some()
            || !std::io::IsTerminal::is_terminal(&std::io::stderr());
        let bar = if hidden {
            ProgressBar::with_draw_target(Some(total_points), ProgressDrawTarget::hidden())
        } else {
            ProgressBar::new(total_points)
        };
        bar.set_style(
            ProgressStyle::with_template(BAR_TEMPLATE)
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_prefix(format!("0/{frames} frames"));
        Bar {
            bar,
            frames_total: frames,
            frames_done: AtomicU64::new(0),
            warned: Mutex::new(WarningLog::default()),
            interrupted,
        }
    }

    /// Clears the bar and prints the warnings, each (kind, curve) once with its time range.
    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
        if !verbosity::status_on() {
            return;
        }
        let log = self.warned.lock().unwrap_or_else(|p| p.into_inner());
        for line in log.lines() {
            eprintln!("warning: {line}");
        }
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
    fn warn(&self, warning: &Warning) {
        let mut log = self.warned.lock().unwrap_or_else(|p| p.into_inner());
        log.add(warning);
    }
    fn frame_done(&self, index: usize, path: &std::path::Path, stats: &FrameStats) {
        let done = self.frames_done.fetch_add(1, Ordering::Relaxed) + 1;
        let chaos_ms = stats.chaos.as_secs_f64() * 1e3;
        self.bar
            .set_prefix(format!("{done}/{} frames", self.frames_total));
        self.bar
            .set_message(format!("frame {index} ({chaos_ms:.0} ms)"));
        if verbosity::verbose_on() {
            self.bar.suspend(|| {
                eprintln!(
                    "frame {index}: chaos game {chaos_ms:.1} ms -> {}",
                    path.display()
                );
            });
        }
    }
}

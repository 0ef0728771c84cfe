//! `nimbus render`: frames of a scene to PNG files.

use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use nimbus::output::PngCompression;
use nimbus::pipeline::{
    FrameSelection, OutputOptions, Overrides, Reporter, frame_settings, render_animation,
    render_storyboard,
};
use nimbus::render::Layout;
use nimbus::render::{FrameStats, Progress};

/// Render a scene's frames to PNG files named `<scene-stem>_NNNNN.png`.
#[derive(Debug, Args)]
pub(crate) struct RenderArgs {
    /// The scene file (.ron or .toml).
    scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
    /// Render only frame N (0-based).
    #[arg(long, conflicts_with_all = ["time", "frames"])]
    frame: Option<usize>,
    /// Render only the frame nearest to time T (seconds).
    #[arg(long, conflicts_with = "frames")]
    time: Option<f64>,
    /// Render frames A..B (half-open) or A..=B (inclusive), 0-based.
    #[arg(long)]
    frames: Option<String>,
    /// PNG compression: `fast` (quick, large) or `small` (slower, about half the size).
    #[arg(long, default_value = "small", value_parser = parse_compression)]
    compression: PngCompression,
    /// Also write `<scene-stem>.gif`, looping at the scene's frame rate.
    #[arg(long)]
    gif: bool,
    /// Skip frames already complete for the same scene content and settings (recorded in
    /// `DIR/<scene-stem>.manifest.json`), so a killed render continues where it stopped.
    #[arg(long)]
    resume: bool,
    /// Render only block I of N (1-based, contiguous) of the frames, for render farms.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Skip the PNG frames (with --gif).
    #[arg(long, requires = "gif")]
    no_png: bool,
    /// Dither the GIF's colour frames (Floyd-Steinberg over each frame's 256 colours); grey
    /// frames are exact and never dithered.
    #[arg(long, requires = "gif")]
    dither: bool,
    /// Write `<scene-stem>_storyboard.png` instead: N frames spread over the animation, one
    /// side-by-side row each (the paper's Figures 1 and 2).
    #[arg(long, value_name = "N", conflicts_with_all = ["frame", "time", "frames", "gif"])]
    storyboard: Option<usize>,
}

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
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Histogram memory budget (e.g. 8G, 512M).
    #[arg(long, value_parser = parse_bytes)]
    max_memory: Option<u64>,
    /// Disk budget for the outputs (e.g. 64G).
    #[arg(long, value_parser = parse_bytes)]
    max_disk: Option<u64>,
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

fn parse_compression(s: &str) -> Result<PngCompression, String> {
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

pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("expected WxH such as 1024x512, got `{s}`");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(format!("the size must be at least 1x1, got `{s}`"));
    }
    Ok((w, h))
}

fn parse_bytes(s: &str) -> Result<u64, String> {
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

pub(crate) fn run(args: RenderArgs, interrupted: &'static AtomicBool) -> anyhow::Result<()> {
    let scene = nimbus::scene::load_scene(&args.scene)?;
    if let Some(rows) = args.storyboard {
        return storyboard(&args, &scene, rows, interrupted);
    }
    let settings = frame_settings(&scene, &args.common.overrides())?;
    let selection = if let Some(n) = args.frame {
        FrameSelection::single(n)
    } else if let Some(t) = args.time {
        if !(t.is_finite() && t >= 0.0) {
            return Err(nimbus::Error::Usage(format!(
                "--time must be a time in seconds >= 0, got {t}"
            ))
            .into());
        }
        FrameSelection::single(scene.nearest_frame(t))
    } else if let Some(f) = &args.frames {
        FrameSelection::parse(f)?
    } else {
        FrameSelection::All
    };
    let count = selection.indices(scene.frame_count())?.len() as u64;
    let mut out = OutputOptions::new(
        args.output.clone(),
        !args.no_png,
        args.gif,
        args.compression,
    );
    out.resume = args.resume;
    out.dither = args.dither;
    out.shard = args
        .shard
        .as_deref()
        .map(nimbus::pipeline::parse_shard)
        .transpose()?;
    if let Some(d) = args.common.max_disk {
        out.max_disk = d;
    }
    let bar = Bar::new(count * settings.points, interrupted);
    let report = render_animation(&scene, &settings, selection, &out, &bar)
        .with_context(|| format!("rendering {}", args.scene.display()));
    bar.finish();
    let report = report?;
    match report.frames.as_slice() {
        [one] => println!("wrote {}", one.display()),
        [first, .., last] => println!(
            "wrote {} frames to {} ({} .. {})",
            report.frames.len(),
            args.output.display(),
            file_name(first),
            file_name(last)
        ),
        [] => {}
    }
    if let Some(gif) = &report.gif {
        println!("wrote {}", gif.display());
    }
    if report.skipped > 0 {
        println!(
            "skipped {} frames already complete (--resume)",
            report.skipped
        );
    }
    eprintln!(
        "{:.2} s wall{}: chaos game {:.2} s, tone map {:.2} s, encoding {:.2} s (overlapped)",
        report.wall.as_secs_f64(),
        if report.frames_in_parallel {
            ", frames in parallel"
        } else {
            ""
        },
        report.chaos.as_secs_f64(),
        report.tone.as_secs_f64(),
        report.encode.as_secs_f64()
    );
    for job in nimbus::segment::run_jobs(&scene, &args.output)? {
        let dir = job.outputs[0].parent().unwrap_or(&args.output).display();
        let n = job.outputs.len();
        println!(
            "segmentation {}: {} segments, {n} files in {dir}",
            job.tag, job.segments
        );
    }
    Ok(())
}

fn storyboard(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
    rows: usize,
    interrupted: &'static AtomicBool,
) -> anyhow::Result<()> {
    let mut overrides = args.common.overrides();
    overrides.layout = Some(Layout::SideBySide);
    let settings = frame_settings(scene, &overrides)?;
    let bar = Bar::new(rows as u64 * settings.points, interrupted);
    let image = render_storyboard(scene, &settings, rows, &bar);
    bar.finish();
    let image = image?;
    nimbus::pipeline::prepare_dir(&args.output)?;
    let path = args.output.join(format!("{}_storyboard.png", scene.stem()));
    nimbus::output::write_image(&path, &image, args.compression)?;
    println!("wrote {}", path.display());
    Ok(())
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

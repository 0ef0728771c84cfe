//! `nimbus render`: frames of a scene to PNG files.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use clap::Args;

use super::common::{Bar, CommonArgs, check_time, choice};
use super::verbosity::{detail, status};
use nimbus::output::PngCompression;
use nimbus::pipeline::{
    FrameSelection, OutputOptions, frame_settings, render_animation, render_storyboard,
};
use nimbus::style::Layout;

/// Render a scene's frames to PNG files named `<scene-stem>_NNNNN.png`.
#[derive(Debug, Args)]
// What `--no-png` leaves to write: a GIF, a video or both.
#[command(group(clap::ArgGroup::new("sequence").args(["gif", "video"]).multiple(true)))]
pub(crate) struct RenderArgs {
    /// The scene file (.ron or .toml).
    scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(short, long, required_unless_present_any = ["points_ply", "volume"])]
    pub(super) output: Option<PathBuf>,
    #[command(flatten)]
    pub(super) common: CommonArgs,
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
    #[arg(long, default_value = "small", value_parser = choice::<PngCompression>(PngCompression::NAMES))]
    compression: PngCompression,
    /// Also write `<scene-stem>.gif`, looping at the scene's frame rate.
    #[arg(long)]
    gif: bool,
    /// Skip frames already complete for the same scene content and settings (recorded in
    /// `DIR/<scene-stem>.manifest.json`), so a killed render continues where it stopped.
    #[arg(long)]
    resume: bool,
    /// Render only block I of N (1-based, contiguous) of the frames, for render farms; `auto`
    /// reads I and N from a Slurm job array, a Kubernetes indexed Job or GNU parallel.
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<String>,
    /// The number of shards for `--shard auto` or `--points-shard auto` where the scheduler
    /// does not export it (Kubernetes indexed Jobs, GNU parallel).
    #[arg(long, value_name = "N")]
    pub(super) shards: Option<usize>,
    /// Draw only share I of N of the points of the frame given by --frame (or --time) and write
    /// its histograms to DIR/<scene-stem>_NNNNN.part-I-of-N.nhist, for `nimbus merge`; `auto`
    /// as for --shard. Renders no image.
    #[arg(long, value_name = "I/N|auto", requires = "output", conflicts_with_all = ["frames", "gif", "storyboard", "video", "shard", "resume", "points_ply", "volume"])]
    pub(super) points_shard: Option<String>,
    /// Skip the PNG frames (with --gif or --video): the frames go from memory into the GIF and
    /// the video, and nothing is left to --resume.
    #[arg(long, requires = "sequence")]
    no_png: bool,
    /// Dither the GIF's colour frames (Floyd-Steinberg over each frame's 256 colours); grey
    /// frames are exact and never dithered.
    #[arg(long, requires = "gif")]
    dither: bool,
    /// Also encode the frames into a video, OUT.mp4 (H.264) or OUT.webm (VP9), through
    /// `ffmpeg` on PATH, at the scene's frame rate.
    #[arg(long, value_name = "OUT", conflicts_with_all = ["shard", "storyboard"])]
    video: Option<PathBuf>,
    /// Write `<scene-stem>_storyboard.png` instead: N frames spread over the animation, one
    /// side-by-side row each (the paper's Figures 1 and 2).
    #[arg(long, value_name = "N", conflicts_with_all = ["frame", "time", "frames", "gif"])]
    storyboard: Option<usize>,
    /// Write N attractor points (1..=1e13, 15 bytes each, within --max-disk) of the frame
    /// given by --frame (or --time) in world coordinates with their colours as a PLY point
    /// cloud (`x y z` float, `red green blue` uchar) that Blender and MeshLab open; a 2-D
    /// scene's points get z = 0. Renders no images.
    #[arg(long, num_args = 2, value_names = ["OUT.ply", "N"], conflicts_with_all = ["frames", "gif", "storyboard", "video", "shard", "resume"])]
    points_ply: Option<Vec<String>>,
    /// Write the lit density volume (extinction per world unit) of the frame given by --frame
    /// (or --time) as an OpenVDB file: a float grid named `density` with the voxel size and
    /// position in world units, which Blender and Houdini import. Needs a scene with `light`.
    /// Renders no images.
    #[arg(long, value_name = "OUT.vdb", conflicts_with_all = ["frames", "gif", "storyboard", "video", "shard", "resume", "points_ply"])]
    volume: Option<PathBuf>,
}

impl RenderArgs {
    /// The output directory (clap requires it unless `--points-ply` is given, which returns
    /// before any use).
    pub(super) fn out_dir(&self) -> &std::path::Path {
        self.output.as_deref().unwrap_or(std::path::Path::new("."))
    }
}

/// `--points-ply OUT.ply N`: the frame's attractor points as a PLY point cloud.
fn points_ply(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
    ply: &[String],
    interrupted: &AtomicBool,
) -> anyhow::Result<()> {
    let [path, n] = ply else {
        anyhow::bail!(nimbus::Error::Base(nimbus::Failure::Usage(
            "--points-ply takes OUT.ply and N".into()
        )));
    };
    let usage = |m: String| nimbus::Error::Base(nimbus::Failure::Usage(m));
    let count = super::common::parse_count(n).map_err(|e| usage(format!("--points-ply: {e}")))?;
    nimbus::scene::check_points(count).map_err(|e| usage(format!("--points-ply: {e}")))?;
    // The points are streamed into the file (15 bytes each): the disk is the budget.
    let bytes = count.saturating_mul(15);
    let max_disk = args
        .common
        .max_disk
        .unwrap_or(nimbus::pipeline::DEFAULT_MAX_DISK);
    if bytes > max_disk {
        anyhow::bail!(nimbus::Error::Base(nimbus::Failure::Budget {
            what: format!("a PLY file of {count} points"),
            estimate: nimbus::render::human_bytes(bytes),
            limit: nimbus::render::human_bytes(max_disk),
            budget: nimbus::Budget::Disk,
        }));
    }
    let frame = one_frame(args, scene, "--points-ply")?;
    let seed = args.common.overrides().seed.unwrap_or(scene.render().seed);
    let path = PathBuf::from(path);
    nimbus::pipeline::write_attractor_points(scene, frame, count, seed, &path, interrupted)?;
    status!("wrote {} ({count} points of frame {frame})", path.display());
    Ok(())
}

/// The one frame `--frame` or `--time` names, which `flag` needs.
pub(super) fn one_frame(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
    flag: &str,
) -> anyhow::Result<usize> {
    let frame = match (args.frame, args.time) {
        (Some(f), _) => f,
        (None, Some(t)) => time_frame(t, scene)?,
        (None, None) => {
            anyhow::bail!(nimbus::Error::Base(nimbus::Failure::Usage(format!(
                "{flag} needs --frame F (or --time T)"
            ))))
        }
    };
    nimbus::pipeline::FrameSelection::single(frame).indices(scene.frame_count())?;
    Ok(frame)
}

/// `--volume OUT.vdb`: the frame's lit density volume as an OpenVDB file.
fn volume(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
    path: &std::path::Path,
    interrupted: &'static AtomicBool,
) -> anyhow::Result<()> {
    let frame = one_frame(args, scene, "--volume")?;
    let settings = frame_settings(scene, &args.common.overrides())?;
    let bar = Bar::new(settings.points, 1, interrupted);
    let written = nimbus::pipeline::write_frame_volume(scene, &settings, frame, path, &bar);
    bar.finish();
    written?;
    status!(
        "wrote {} (the density volume of frame {frame})",
        path.display()
    );
    Ok(())
}

pub(crate) fn run(args: RenderArgs, interrupted: &'static AtomicBool) -> anyhow::Result<()> {
    let scene = nimbus::scene::load_scene(&args.scene).map_err(nimbus::Error::from)?;
    if let Some(ply) = &args.points_ply {
        return points_ply(&args, &scene, ply, interrupted);
    }
    if let Some(path) = &args.volume {
        return volume(&args, &scene, path, interrupted);
    }
    if let Some(spec) = &args.points_shard {
        return super::parts::render_part(&args, &scene, spec, interrupted);
    }
    // A job its mesh cannot satisfy fails now, not after every frame was rendered.
    nimbus::pipeline::check_jobs(&scene)?;
    if let Some(rows) = args.storyboard {
        return storyboard(&args, &scene, rows, interrupted);
    }
    if scene.curves().is_empty() {
        // Segmentation jobs alone: no cloud frames to render.
        return run_scene_jobs(&scene, args.out_dir());
    }
    let settings = frame_settings(&scene, &args.common.overrides())?;
    // The budget `check` applies, with its message, before anything is rendered.
    nimbus::render::check_memory(&settings)?;
    let selection = frame_selection(&args, &scene)?;
    let indices = selection.indices(scene.frame_count())?;
    let count = indices.len() as u64;
    if let Some(video) = &args.video {
        nimbus::output::VideoFormat::from_path(video).map_err(nimbus::Error::from)?;
        nimbus::output::check_ffmpeg().map_err(nimbus::Error::from)?;
        // The video is written after every frame: a path it cannot go to fails now.
        nimbus::files::check_writable(video).map_err(nimbus::Error::from)?;
    }
    let out = output_options(&args)?;
    if args.gif
        && let Some(problem) = nimbus::output::gif_fps_problem(scene.fps())
    {
        eprintln!("warning: --gif: {problem}");
    }
    let bar = Bar::new(count * settings.points, count, interrupted);
    let report = render_animation(&scene, &settings, selection, &out, &bar)
        .with_context(|| format!("rendering {}", args.scene.display()));
    bar.finish();
    let report = report?;
    say_written(&args, &report);
    if let Some(video) = &args.video {
        if args.no_png {
            // Piped while the frames were encoded (`output_options`).
            say_video(video, count, scene.fps());
        } else {
            encode_video(&args, &scene, indices, video)?;
        }
    }
    detail!(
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
    run_scene_jobs(&scene, args.out_dir())
}

/// The frames `--frame`, `--time` or `--frames` ask for (all by default).
fn frame_selection(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
) -> anyhow::Result<FrameSelection> {
    Ok(if let Some(n) = args.frame {
        FrameSelection::single(n)
    } else if let Some(t) = args.time {
        FrameSelection::single(time_frame(t, scene)?)
    } else if let Some(f) = &args.frames {
        FrameSelection::parse(f)?
    } else {
        FrameSelection::All
    })
}

/// The frame nearest to `--time t`, the one rule for every use of the flag. Past the end is
/// out of range, like `--frame` past the last frame (half a frame of slack: the nearest frame
/// is then the last).
fn time_frame(t: f64, scene: &nimbus::scene::Scene) -> anyhow::Result<usize> {
    check_time(t)?;
    let end = scene.duration() + 0.5 / scene.fps();
    if t > end {
        return Err(nimbus::Error::Base(nimbus::Failure::Usage(format!(
            "--time {t} is past the end of the animation: it lasts {} s ({} frames at {} fps)",
            scene.duration(),
            scene.frame_count(),
            scene.fps()
        )))
        .into());
    }
    Ok(scene.nearest_frame(t))
}

/// What to write and how, from the flags.
fn output_options(args: &RenderArgs) -> anyhow::Result<OutputOptions> {
    let mut out = OutputOptions::new(
        args.out_dir().to_path_buf(),
        !args.no_png,
        args.gif,
        args.compression,
    );
    out.resume = args.resume;
    out.dither = args.dither;
    // Without PNG files the frames go straight from memory into ffmpeg; with them the video is
    // encoded from the files afterwards, which also covers the frames --resume skipped.
    if args.no_png {
        out.video.clone_from(&args.video);
    }
    out.shard = args
        .shard
        .as_deref()
        .map(|s| super::parts::resolve(s, args.shards, nimbus::Setting::Shard))
        .transpose()?;
    if out.shard.is_none() && args.shards.is_some() {
        return Err(nimbus::Error::Base(nimbus::Failure::Usage(
            "--shards N goes with --shard auto or --points-shard auto".into(),
        ))
        .into());
    }
    if let Some(d) = args.common.max_disk {
        out.max_disk = d;
    }
    Ok(out)
}

/// One status line per kind of output written (frames, GIF, skipped frames).
fn say_written(args: &RenderArgs, report: &nimbus::pipeline::RenderReport) {
    match report.frames.as_slice() {
        [one] => status!("wrote {}", one.display()),
        [first, .., last] => status!(
            "wrote {} frames to {} ({} .. {})",
            report.frames.len(),
            args.out_dir().display(),
            file_name(first),
            file_name(last)
        ),
        [] => {}
    }
    if let Some(gif) = &report.gif {
        status!("wrote {}", gif.display());
    }
    if report.skipped > 0 {
        status!(
            "skipped {} frames already complete (--resume)",
            report.skipped
        );
    }
}

/// Encodes the rendered frames `indices` into `video` through ffmpeg.
fn encode_video(
    args: &RenderArgs,
    scene: &nimbus::scene::Scene,
    indices: impl Iterator<Item = usize>,
    video: &std::path::Path,
) -> anyhow::Result<()> {
    let stem = scene.stem();
    let frames: Vec<PathBuf> = indices
        .map(|i| {
            args.out_dir()
                .join(nimbus::output::frame_file_name(&stem, i))
        })
        .collect();
    nimbus::output::encode_video(&frames, scene.fps(), video).map_err(nimbus::Error::from)?;
    say_video(video, frames.len() as u64, scene.fps());
    Ok(())
}

fn say_video(video: &std::path::Path, frames: u64, fps: f64) {
    let plural = if frames == 1 { "" } else { "s" };
    status!(
        "wrote {} ({frames} frame{plural} at {fps} fps)",
        video.display()
    );
}

/// Runs the scene's segmentation jobs and prints one result line each.
fn run_scene_jobs(scene: &nimbus::scene::Scene, output: &std::path::Path) -> anyhow::Result<()> {
    for job in nimbus::pipeline::run_jobs(scene.jobs(), output)? {
        let dir = job.outputs[0].parent().unwrap_or(output).display();
        let n = job.outputs.len();
        println!(
            "segmentation {}: {} segments, {n} files in {dir}",
            job.tag, job.segments
        );
        if job.segments == 1 {
            super::verbosity::status!(
                "hint: segmentation {} has one segment; give it a larger k or a lower threshold",
                job.tag
            );
        }
    }
    for path in nimbus::pipeline::measure::run_measure_jobs(scene.measure_jobs(), output)? {
        status!("measures: wrote {}", path.display());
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
    let bar = Bar::new(rows as u64 * settings.points, rows as u64, interrupted);
    let max_disk = args
        .common
        .max_disk
        .unwrap_or(nimbus::pipeline::DEFAULT_MAX_DISK);
    let image = render_storyboard(scene, &settings, rows, max_disk, &bar);
    bar.finish();
    let image = image?;
    nimbus::files::prepare_dir(args.out_dir()).map_err(nimbus::Error::from)?;
    let path = args
        .out_dir()
        .join(format!("{}_storyboard.png", scene.stem()));
    nimbus::output::write_png(&path, &image, args.compression).map_err(nimbus::Error::from)?;
    status!("wrote {}", path.display());
    Ok(())
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

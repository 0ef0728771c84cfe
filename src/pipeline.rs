//! Scene to files: which frames to render, with which settings, and where they go.
//!
//! This is the orchestration the `render` and `watch` subcommands share; it reports through a
//! [`Reporter`] so the library never touches a terminal.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::geom::CurveSpec;
use crate::output::PngCompression;
use crate::render::{
    FrameSettings, FrameStats, Histogram, Image, Layout, Progress, chaos_pass, compose,
    render_frame,
};
use crate::scene::Scene;
use crate::{Error, Result};

/// Which frames of an animation to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameSelection {
    /// Every frame.
    #[default]
    All,
    /// Frames `start..end` (half-open, 0-based); `end` is clamped to the frame count.
    Range {
        /// First frame.
        start: usize,
        /// One past the last frame.
        end: usize,
    },
}

impl FrameSelection {
    /// Parses `A..B` (half-open), `A..=B` (inclusive), `A..` (to the end) or a single `N`.
    ///
    /// # Errors
    /// [`Error::Usage`] for anything else or an empty range.
    pub fn parse(s: &str) -> Result<FrameSelection> {
        let bad = || {
            Error::Usage(format!(
                "--frames expects A..B, A..=B, A.. or N (0-based frame indices), got `{s}`"
            ))
        };
        let num = |t: &str| t.trim().parse::<usize>().map_err(|_| bad());
        let (start, end) = if let Some((a, b)) = s.split_once("..=") {
            (num(a)?, num(b)?.checked_add(1).ok_or_else(bad)?)
        } else if let Some((a, b)) = s.split_once("..") {
            (
                num(a)?,
                if b.trim().is_empty() {
                    usize::MAX
                } else {
                    num(b)?
                },
            )
        } else {
            let n = num(s)?;
            (n, n + 1)
        };
        if start >= end {
            return Err(Error::Usage(format!("--frames {s} selects no frame")));
        }
        Ok(FrameSelection::Range { start, end })
    }

    /// A single frame.
    pub fn single(i: usize) -> FrameSelection {
        FrameSelection::Range {
            start: i,
            end: i + 1,
        }
    }

    /// The selected frame indices of an animation of `count` frames.
    ///
    /// # Errors
    /// [`Error::Usage`] when the selection starts past the last frame.
    pub fn indices(&self, count: usize) -> Result<std::ops::Range<usize>> {
        match *self {
            FrameSelection::All => Ok(0..count),
            FrameSelection::Range { start, end } => {
                if start >= count {
                    Err(Error::Usage(format!(
                        "frame {start} does not exist: the animation has {count} frame{} (0..{count})",
                        if count == 1 { "" } else { "s" }
                    )))
                } else {
                    Ok(start..end.min(count))
                }
            }
        }
    }
}

/// Overrides of scene settings from the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Seed.
    pub seed: Option<u64>,
    /// Points per frame.
    pub points: Option<u64>,
    /// Output size.
    pub size: Option<(u32, u32)>,
    /// Worker threads.
    pub threads: Option<usize>,
    /// Histogram memory budget in bytes.
    pub max_memory: Option<u64>,
    /// Layout (the storyboard forces side-by-side).
    pub layout: Option<Layout>,
}

/// The number of threads to use when none is given: the machine's parallelism.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Resolves a scene and overrides into frame settings (the view fitted once for the whole
/// animation).
///
/// # Errors
/// [`Error::Geom`] when a sampled frame's IFS diverges while fitting the view.
pub fn frame_settings(scene: &Scene, o: &Overrides) -> Result<FrameSettings> {
    let (width, height) = o.size.unwrap_or((scene.canvas.width, scene.canvas.height));
    if width == 0 || height == 0 {
        return Err(Error::Usage(format!("--size {width}x{height} is empty")));
    }
    let layout = o.layout.unwrap_or(scene.canvas.layout);
    let view = scene.resolve_view(width, height, layout)?;
    Ok(FrameSettings {
        width,
        height,
        supersample: scene.canvas.supersample,
        points: o.points.unwrap_or(scene.render.points),
        seed: o.seed.unwrap_or(scene.render.seed),
        threads: o.threads.unwrap_or_else(default_threads).max(1),
        warmup: scene.render.warmup,
        tone: scene.render.tone,
        layout,
        view,
        background: scene.canvas.background,
        foreground: scene.canvas.foreground,
        max_memory: o.max_memory.unwrap_or(crate::render::DEFAULT_MAX_MEMORY),
    })
}

/// Receives what a render does, for a progress bar or a log.
pub trait Reporter: Progress {
    /// A warning about the scene (printed once per distinct text by the caller's choice).
    fn warn(&self, _message: &str) {}
    /// A frame was written.
    fn frame_done(&self, _index: usize, _path: &Path, _stats: &FrameStats) {}
}

/// A reporter that reports nothing and never cancels.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;
impl Progress for Silent {}
impl Reporter for Silent {}

/// Renders frame `i` of `scene` into an image.
///
/// # Errors
/// [`Error::Geom`] when the frame's IFS diverges; the errors of [`render_frame`].
pub fn render_scene_frame(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<(Image, FrameStats)> {
    let (curves, ifs, warnings) = scene.frame_ifs(i)?;
    for w in &warnings {
        reporter.warn(w);
    }
    render_frame(&curves, &ifs, settings, i as u64, reporter)
}

/// What a render wrote and what it cost.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RenderReport {
    /// The PNG frames, in frame order.
    pub frames: Vec<PathBuf>,
    /// The GIF, when one was written.
    pub gif: Option<PathBuf>,
    /// Time in the chaos game, summed over frames (exceeds the wall time when frames render in
    /// parallel).
    pub chaos: Duration,
    /// Time tone mapping and laying out, summed (on the encoder thread, overlapped with
    /// rendering).
    pub tone: Duration,
    /// Time encoding and writing, summed (overlapped with rendering).
    pub encode: Duration,
    /// Wall time of the whole render.
    pub wall: Duration,
    /// Frames skipped because the manifest showed them complete (`resume`).
    pub skipped: usize,
    /// Whether frames were rendered in parallel (one thread each) rather than one at a time
    /// with every thread on the frame.
    pub frames_in_parallel: bool,
}

/// Where and how an animation is written.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputOptions {
    /// Output directory (created if missing).
    pub dir: PathBuf,
    /// Write `<stem>_NNNNN.png` frames.
    pub png: bool,
    /// Write `<stem>.gif`.
    pub gif: bool,
    /// PNG compression.
    pub compression: PngCompression,
    /// Skip frames the manifest records as complete for the same scene content and settings.
    pub resume: bool,
    /// Render only block `i` of `n` (1-based) of the selected frames.
    pub shard: Option<(usize, usize)>,
    /// Disk budget for the outputs, in bytes.
    pub max_disk: u64,
}

impl OutputOptions {
    /// PNG frames (and optionally a GIF) in `dir`, no resume, no shard, the default disk budget.
    pub fn new(dir: impl Into<PathBuf>, png: bool, gif: bool, compression: PngCompression) -> Self {
        Self {
            dir: dir.into(),
            png,
            gif,
            compression,
            resume: false,
            shard: None,
            max_disk: DEFAULT_MAX_DISK,
        }
    }
}

/// The default disk budget for a render's outputs: 64 GiB.
pub const DEFAULT_MAX_DISK: u64 = 64 << 30;

/// Parses `I/N` with 1 <= I <= N.
///
/// # Errors
/// [`Error::Usage`] for anything else.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::Usage(format!("--shard expects I/N with 1 <= I <= N, got `{s}`"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Block `i` of `n` (1-based, contiguous, sizes differing by at most one) of `range`.
pub fn shard_range(
    range: std::ops::Range<usize>,
    (i, n): (usize, usize),
) -> std::ops::Range<usize> {
    let len = range.len();
    range.start + len * (i - 1) / n..range.start + len * i / n
}

/// The resume key of frame `i`: what its pixels depend on (the scene's content, wherever the
/// file lives, the settings but not the thread count, the frame index, the compression and the
/// nimbus version).
pub fn frame_key(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    compression: PngCompression,
) -> String {
    let mut scene = scene.clone();
    scene.path = PathBuf::new();
    let settings = FrameSettings {
        threads: 1,
        ..settings.clone()
    };
    let text = format!(
        "{scene:?}|{settings:?}|{i}|{compression:?}|{}",
        env!("CARGO_PKG_VERSION")
    );
    crate::output::manifest::sha256_hex(text.as_bytes())
}

/// Refuses outputs that would exceed the disk budget (uncompressed size as the upper bound).
///
/// # Errors
/// [`Error::Budget`] with the estimate and the flag that raises the limit.
pub fn check_disk(settings: &FrameSettings, frames: usize, out: &OutputOptions) -> Result<()> {
    let frame_bytes = u64::from(settings.width) * u64::from(settings.height) * 3;
    let per_frame = frame_bytes * (u64::from(out.png) + u64::from(out.gif));
    let total = per_frame.saturating_mul(frames as u64);
    if total > out.max_disk {
        return Err(Error::Budget {
            what: format!(
                "{frames} frames of {}x{} pixels",
                settings.width, settings.height
            ),
            estimate: crate::render::human_bytes(total),
            limit: crate::render::human_bytes(out.max_disk),
            flag: "--max-disk".into(),
        });
    }
    Ok(())
}

/// Whether frames of `points` each should render in parallel, one thread per frame: when a frame
/// has too few chunks to keep every thread busy, a frame per thread balances better. The pixels
/// are the same either way.
pub fn frames_in_parallel(points: u64, threads: usize, frames: usize) -> bool {
    let chunks = points.div_ceil(crate::render::CHUNK_POINTS);
    threads > 1 && frames > 1 && chunks < 8 * threads as u64
}

/// Renders the selected frames of `scene`: PNG frames `<dir>/<stem>_NNNNN.png` and/or a looping
/// GIF `<dir>/<stem>.gif` at the scene's frame rate. Encoding runs on its own thread, overlapped
/// with the rendering of later frames.
///
/// # Errors
/// [`Error::Write`] when `dir` cannot be created or an output cannot be written; the errors of
/// [`render_scene_frame`]. Outputs already written stay (each is complete); a GIF is written
/// only when every frame succeeded.
pub fn render_animation(
    scene: &Scene,
    settings: &FrameSettings,
    selection: FrameSelection,
    out: &OutputOptions,
    reporter: &dyn Reporter,
) -> Result<RenderReport> {
    let start = Instant::now();
    let mut indices = selection.indices(scene.frame_count())?;
    if let Some(shard) = out.shard {
        if out.gif {
            return Err(Error::Usage(
                "--shard renders part of the frames: build the GIF with `nimbus assemble`".into(),
            ));
        }
        indices = shard_range(indices, shard);
    }
    if out.resume && out.gif {
        return Err(Error::Usage(
            "--resume skips frames a GIF would need: build the GIF with `nimbus assemble`".into(),
        ));
    }
    crate::render::check_memory(settings)?;
    check_disk(settings, indices.len(), out)?;
    prepare_dir(&out.dir)?;
    if out.resume {
        remove_stale_temp_files(&out.dir);
    }
    let stem = scene.stem();
    let manifest_path = crate::output::manifest::Manifest::path(&out.dir, &stem, out.shard);
    let manifest = crate::output::manifest::Manifest::load(&manifest_path);
    let keys: std::collections::HashMap<usize, String> = indices
        .clone()
        .map(|i| (i, frame_key(scene, settings, i, out.compression)))
        .collect();
    let todo: Vec<usize> = indices
        .clone()
        .filter(|i| {
            !(out.resume
                && manifest.is_complete(
                    &out.dir,
                    &crate::output::frame_file_name(&stem, *i),
                    &keys[i],
                ))
        })
        .collect();
    let skipped = indices.len() - todo.len();
    let parallel = frames_in_parallel(settings.points, settings.threads, todo.len());
    let delays = crate::output::gif_delays(scene.fps, todo.len());
    let gif_path = out.dir.join(format!("{stem}.gif"));
    let (tx, rx) = std::sync::mpsc::sync_channel::<Chaosed>(4);
    std::thread::scope(|scope| {
        let encoder = scope.spawn(|| {
            let sink = FrameSink {
                out,
                stem: &stem,
                gif_path: &gif_path,
                delays: &delays,
                keys: &keys,
                manifest,
                manifest_path: &manifest_path,
            };
            encode_frames(rx, settings, sink, reporter)
        });
        let rendered = render_in_order(scene, settings, todo, parallel, reporter, |frame| {
            tx.send(frame).is_ok()
        });
        drop(tx);
        let encoded = encoder
            .join()
            .unwrap_or_else(|_| Err(Error::Usage("the encoder thread panicked".into())));
        let chaos = rendered?;
        let mut report = encoded?;
        report.chaos = chaos;
        report.skipped = skipped;
        report.wall = start.elapsed();
        report.frames_in_parallel = parallel;
        Ok(report)
    })
}

/// A frame after its chaos game, on its way to the encoder thread, which tone-maps, lays out
/// and encodes it (so that work overlaps with the next frames' chaos games).
struct Chaosed {
    index: usize,
    hist: Histogram,
    curves: Vec<CurveSpec>,
    stats: FrameStats,
}

fn chaos_frame(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<Chaosed> {
    let (curves, ifs, warnings) = scene.frame_ifs(i)?;
    for w in &warnings {
        reporter.warn(w);
    }
    let (hist, stats) = chaos_pass(&ifs, settings, i as u64, reporter)?;
    Ok(Chaosed {
        index: i,
        hist,
        curves,
        stats,
    })
}

/// Runs the chaos games of `indices` and hands each frame to `sink` in frame order; stops early
/// when `sink` returns false (the encoder failed). Returns the summed chaos time.
fn render_in_order(
    scene: &Scene,
    settings: &FrameSettings,
    indices: Vec<usize>,
    parallel: bool,
    reporter: &dyn Reporter,
    mut sink: impl FnMut(Chaosed) -> bool,
) -> Result<Duration> {
    let mut chaos = Duration::ZERO;
    if !parallel {
        for i in indices {
            let frame = chaos_frame(scene, settings, i, reporter)?;
            chaos += frame.stats.chaos;
            if !sink(frame) {
                break;
            }
        }
        return Ok(chaos);
    }
    let single = FrameSettings {
        threads: 1,
        ..settings.clone()
    };
    let pool = crate::render::thread_pool(settings.threads)?;
    for group in indices.chunks(settings.threads) {
        use rayon::prelude::*;
        let frames: Vec<Result<Chaosed>> = pool.install(|| {
            group
                .par_iter()
                .map(|&i| chaos_frame(scene, &single, i, reporter))
                .collect()
        });
        for frame in frames {
            let frame = frame?;
            chaos += frame.stats.chaos;
            if !sink(frame) {
                return Ok(chaos);
            }
        }
    }
    Ok(chaos)
}

/// Where the encoder thread puts frames, and the manifest it keeps up to date.
struct FrameSink<'a> {
    out: &'a OutputOptions,
    stem: &'a str,
    gif_path: &'a Path,
    delays: &'a [u16],
    keys: &'a std::collections::HashMap<usize, String>,
    manifest: crate::output::manifest::Manifest,
    manifest_path: &'a Path,
}

/// The encoder thread: tone map and layout, then PNG frames (recorded in the manifest) and the
/// GIF, in frame order.
fn encode_frames(
    rx: std::sync::mpsc::Receiver<Chaosed>,
    settings: &FrameSettings,
    mut sink: FrameSink<'_>,
    reporter: &dyn Reporter,
) -> Result<RenderReport> {
    use crate::output::manifest::sha256_hex;
    let out = sink.out;
    let mut report = RenderReport::default();
    let mut gif: Option<crate::output::GifSequence> = None;
    let mut last_save = Instant::now();
    let mut save_cost = Duration::ZERO;
    let mut unsaved = false;
    for (n, frame) in rx.into_iter().enumerate() {
        let Chaosed {
            index: i,
            hist,
            curves,
            mut stats,
        } = frame;
        let t = Instant::now();
        let (image, lit) = compose(&hist, &curves, settings);
        drop(hist);
        stats.tone = t.elapsed();
        stats.lit_pixels = lit;
        report.tone += stats.tone;
        let t = Instant::now();
        let name = crate::output::frame_file_name(sink.stem, i);
        let path = out.dir.join(&name);
        if out.png {
            let mut bytes = Vec::new();
            crate::output::encode_png(
                &mut bytes,
                &path,
                &image.data,
                image.width,
                image.height,
                image.channels,
                out.compression,
            )?;
            crate::output::write_atomic(&path, |w| {
                w.write_all(&bytes).map_err(|source| Error::Write {
                    path: path.clone(),
                    source,
                    user_fixable: false,
                })
            })?;
            sink.manifest
                .record(&name, sink.keys[&i].clone(), sha256_hex(&bytes));
            unsaved = true;
            // Saving costs at most about 5 % of the time between saves, so a killed render
            // loses the records of only its last few frames, however long the manifest grows.
            if last_save.elapsed() > save_cost * 20 {
                let t = Instant::now();
                sink.manifest.save(sink.manifest_path)?;
                save_cost = t.elapsed();
                last_save = Instant::now();
                unsaved = false;
            }
        }
        if out.gif {
            if gif.is_none() {
                let palette = image
                    .indexed
                    .as_ref()
                    .map(|ix| ix.palette.clone())
                    .unwrap_or_default();
                gif = Some(crate::output::GifSequence::create(
                    sink.gif_path,
                    image.width,
                    image.height,
                    &palette,
                )?);
            }
            if let Some(g) = gif.as_mut() {
                g.add(&image, sink.delays.get(n).copied().unwrap_or(2))?;
            }
        }
        report.encode += t.elapsed();
        reporter.frame_done(i, &path, &stats);
        if out.png {
            report.frames.push(path);
        }
    }
    if unsaved {
        sink.manifest.save(sink.manifest_path)?;
    }
    if let Some(g) = gif {
        let t = Instant::now();
        g.finish()?;
        report.encode += t.elapsed();
        report.gif = Some(sink.gif_path.to_path_buf());
    }
    Ok(report)
}

/// Renders `rows` frames spread evenly over the animation (first and last included), each as
/// a side-by-side row of `settings`' size, stacked into one image: the layout of the paper's
/// Figures 1 and 2. `settings` should have been resolved with the side-by-side layout.
///
/// # Errors
/// [`Error::Usage`] for zero rows; the errors of [`render_scene_frame`].
pub fn render_storyboard(
    scene: &Scene,
    settings: &FrameSettings,
    rows: usize,
    reporter: &dyn Reporter,
) -> Result<Image> {
    if rows == 0 {
        return Err(Error::Usage("--storyboard needs at least 1 row".into()));
    }
    let count = scene.frame_count();
    let mut levels = Vec::new();
    let mut palette = Vec::new();
    for r in 0..rows {
        let i = if rows == 1 {
            count - 1
        } else {
            (r * (count - 1) + (rows - 1) / 2) / (rows - 1)
        };
        let (image, _) = render_scene_frame(scene, settings, i, reporter)?;
        let ix = image
            .indexed
            .ok_or_else(|| Error::Usage("storyboard rows must be indexed".into()))?;
        if r > 0 {
            // A dim line between rows.
            levels.extend(std::iter::repeat_n(64u8, settings.width as usize));
        }
        levels.extend_from_slice(&ix.levels);
        palette = ix.palette;
    }
    let height = (levels.len() / settings.width as usize) as u32;
    Ok(Image::from_levels(levels, settings.width, height, palette))
}

/// Removes nimbus temporary files that a killed render left in `dir` (a process killed with
/// SIGKILL cannot clean up after itself). Only `--resume` does this: it must not run while
/// another render writes into the same directory.
fn remove_stale_temp_files(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if crate::output::is_temp_file(&e.path()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// Creates the output directory (and parents) when missing.
///
/// # Errors
/// [`Error::Write`] (user-fixable) when it cannot be created or is not a directory.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Write {
            path: dir.to_path_buf(),
            source: std::io::Error::other("exists and is not a directory"),
            user_fixable: true,
        });
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
        user_fixable: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_frames_only_when_chunks_are_few() {
        assert!(frames_in_parallel(200_000, 2, 10));
        assert!(!frames_in_parallel(200_000, 2, 1));
        assert!(!frames_in_parallel(200_000, 1, 10));
        assert!(!frames_in_parallel(20_000_000, 2, 10));
    }

    #[test]
    fn shards_are_contiguous_and_cover_everything() {
        for n in 1..6 {
            let mut next = 3;
            for i in 1..=n {
                let r = shard_range(3..20, (i, n));
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, 20);
        }
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        for bad in ["0/3", "4/3", "1/0", "x", "1-2"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn frame_ranges_parse_like_rust() {
        assert_eq!(
            FrameSelection::parse("2..5").unwrap(),
            FrameSelection::Range { start: 2, end: 5 }
        );
        assert_eq!(
            FrameSelection::parse("2..=5").unwrap(),
            FrameSelection::Range { start: 2, end: 6 }
        );
        assert_eq!(
            FrameSelection::parse("7").unwrap(),
            FrameSelection::single(7)
        );
        assert_eq!(
            FrameSelection::parse("3..").unwrap().indices(10).unwrap(),
            3..10
        );
        for bad in ["5..2", "3..3", "a..b", "", "-1..2"] {
            assert!(FrameSelection::parse(bad).is_err(), "{bad}");
        }
        assert!(FrameSelection::single(10).indices(10).is_err());
        assert_eq!(
            FrameSelection::parse("8..20").unwrap().indices(10).unwrap(),
            8..10
        );
    }
}

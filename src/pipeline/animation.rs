//! Frame sequences and GIFs: the chaos games run in order (or several frames at once), and an
//! encoder thread tone-maps, lays out, writes and records each frame, overlapped with the
//! rendering of later frames.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::farm::{DEFAULT_MAX_DISK, check_disk, frame_key, shard_range};
use super::{FrameSelection, Reporter};
use crate::files::prepare_dir;
use crate::output::PngCompression;
use crate::render::{
    FrameSettings, FrameStats, Histogram, Sketch, chaos_pass, chaos_pass3, compose,
};
use crate::scene::Scene;
use crate::{Error, Result};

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
    /// Dither the GIF's colour frames.
    pub dither: bool,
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
            dither: false,
        }
    }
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
pub(super) struct Chaosed {
    index: usize,
    pub(super) hist: Histogram,
    pub(super) sketch: Sketch,
    pub(super) stats: FrameStats,
}

/// Frame `i`'s chaos game (2-D, or 3-D through the rig's camera at the frame's time), with what
/// its curves panel draws.
pub(super) fn chaos_frame(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<Chaosed> {
    if let Some(rig) = &settings.rig {
        let (curves, ifs, warnings) = super::frame_ifs3(scene, i)?;
        for w in &warnings {
            reporter.warn(w);
        }
        let (camera, fog) = rig.camera_at(scene.frame_time(i));
        let (hist, stats) = chaos_pass3(&ifs, &camera, fog, settings, i as u64, reporter)?;
        return Ok(Chaosed {
            index: i,
            hist,
            sketch: Sketch::Space(curves, camera),
            stats,
        });
    }
    let (curves, ifs, warnings) = super::frame_ifs(scene, i)?;
    for w in &warnings {
        reporter.warn(w);
    }
    let (hist, stats) = chaos_pass(&ifs, settings, i as u64, reporter)?;
    Ok(Chaosed {
        index: i,
        hist,
        sketch: Sketch::Plane(curves),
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
            sketch,
            mut stats,
        } = frame;
        let t = Instant::now();
        let (image, lit) = compose(&hist, &sketch, settings);
        drop(hist);
        stats.tone = t.elapsed();
        stats.lit_pixels = lit;
        report.tone += stats.tone;
        let t = Instant::now();
        let name = crate::output::frame_file_name(sink.stem, i);
        let path = out.dir.join(&name);
        if out.png {
            let mut bytes = Vec::new();
            crate::output::encode_image(&mut bytes, &path, &image, out.compression)?;
            crate::files::write_file_atomic(&path, &bytes)?;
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
                gif = Some(
                    crate::output::GifSequence::create(
                        sink.gif_path,
                        image.width,
                        image.height,
                        &palette,
                    )?
                    .with_dither(out.dither),
                );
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

/// Removes nimbus temporary files that a killed render left in `dir` (a process killed with
/// SIGKILL cannot clean up after itself). Only `--resume` does this: it must not run while
/// another render writes into the same directory.
fn remove_stale_temp_files(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if crate::files::is_temp_file(&e.path()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

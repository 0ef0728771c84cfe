//! Frame sequences and GIFs: the chaos games run in order (or several frames at once), and an
//! encoder thread tone-maps, lays out, writes and records each frame, overlapped with the
//! rendering of later frames.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::farm::{DEFAULT_MAX_DISK, check_disk, frame_key, shard_range};
use super::{FrameSelection, Reporter};
use crate::files::prepare_dir;
use crate::geom::QuadBezier;
use crate::geom::space::SpaceCurve;
use crate::output::PngCompression;
use crate::pixmap::Image;
use crate::render::{
    FrameSettings, FrameStats, Histogram, Sketch, camera_pass, chaos_pass, compose, compose_lit,
};
use crate::scene::Scene;
use crate::{Error, Result, Setting};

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
    /// Pipe every frame into this video (H.264 `.mp4` or VP9 `.webm`, through ffmpeg) at the
    /// scene's frame rate as it is encoded; the video replaces an earlier one only when every
    /// frame succeeded. With `png` false (`render --video --no-png`) no PNG file is written or
    /// read back: the frames go from memory to ffmpeg.
    pub video: Option<PathBuf>,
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
            video: None,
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
/// [`crate::Failure::Write`] when `dir` cannot be created or an output cannot be written; the errors of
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
    let selected = indices.clone();
    if let Some(shard) = out.shard {
        if out.gif {
            return Err(Error::Base(crate::Failure::Option {
                option: Setting::Shard,
                message: "renders part of the frames: build the GIF with `nimbus assemble`".into(),
            }));
        }
        indices = shard_range(indices, shard);
    }
    if out.resume && out.gif {
        return Err(Error::Base(crate::Failure::Option {
            option: Setting::Resume,
            message: "skips frames a GIF would need: build the GIF with `nimbus assemble`".into(),
        }));
    }
    if out.resume && !out.png {
        // The manifest records PNG files: without them there is nothing a resumed render could
        // skip, and a piped video needs every frame anyway.
        return Err(Error::Base(crate::Failure::Option {
            option: Setting::Resume,
            message: "skips frames whose PNG files are complete, and --no-png writes none: \
                      drop --no-png to make a render resumable"
                .into(),
        }));
    }
    if out.resume && out.video.is_some() {
        return Err(Error::Base(crate::Failure::Option {
            option: Setting::Resume,
            message: "skips frames the piped video would need: encode the video after the \
                      frames are complete"
                .into(),
        }));
    }
    crate::render::check_memory(settings)?;
    check_disk(settings, indices.len(), out)?;
    prepare_dir(&out.dir)?;
    if out.resume {
        crate::files::remove_stale_temp_files(&out.dir);
    }
    let stem = scene.stem();
    let manifest_path = crate::output::Manifest::path(&out.dir, &stem, out.shard);
    let mut manifest = crate::output::Manifest::load(&manifest_path);
    manifest.set_selection(selected.start, selected.end);
    // `nimbus assemble` builds the GIF at the frames' own rate.
    manifest.set_fps(scene.fps());
    // The document the frames were rendered from, for their PNG text chunks (hashed when it was
    // parsed: the file may have changed since).
    let scene_sha256 = scene
        .source()
        .map_or_else(String::new, |s| s.sha256().to_string());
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
    let delays = crate::output::gif_delays(scene.fps(), todo.len());
    let todo_len = todo.len();
    let gif_path = out.dir.join(format!("{stem}.gif"));
    // Started before any frame is drawn: a missing ffmpeg or an unwritable path fails now.
    let video = out
        .video
        .as_deref()
        .map(|v| crate::output::VideoStream::start(scene.fps(), v))
        .transpose()?;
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
                scene_sha256: &scene_sha256,
                seed: settings.seed,
                video,
            };
            encode_frames(rx, settings, sink, reporter)
        });
        let rendered = render_in_order(scene, settings, todo, parallel, reporter, |frame| {
            tx.send(frame).is_ok()
        });
        drop(tx);
        let encoded = encoder.join().unwrap_or_else(|_| {
            Err(Error::Base(crate::Failure::Internal(
                "the encoder thread panicked".into(),
            )))
        });
        let chaos = rendered?;
        let (mut report, gif, video) = encoded?;
        // The GIF and the video replace earlier ones only when they hold every frame: a failed
        // or interrupted render drops them (and their temporary files) above or here.
        crate::interrupt::check()?;
        if let Some(v) = video {
            if v.frames() != todo_len {
                return Err(Error::Base(crate::Failure::Internal(format!(
                    "the video got {} of {todo_len} frames; it was not written",
                    v.frames()
                ))));
            }
            let t = Instant::now();
            v.finish()?;
            report.encode += t.elapsed();
        }
        if let Some(g) = gif {
            if g.frames() != todo_len {
                return Err(Error::Base(crate::Failure::Internal(format!(
                    "the GIF got {} of {todo_len} frames; it was not written",
                    g.frames()
                ))));
            }
            let t = Instant::now();
            g.finish()?;
            report.encode += t.elapsed();
            report.gif = Some(gif_path.clone());
        }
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
    pub(super) drawn: Drawn,
    pub(super) sketch: Sketch,
    pub(super) stats: FrameStats,
}

/// What a frame's chaos game made: a histogram to tone-map, or a lit cloud panel.
pub(super) enum Drawn {
    /// The histogram of an unlit frame.
    Counts(Histogram),
    /// A lit frame's cloud panel, already shaded and tone-mapped.
    Lit(super::light::LitPanel),
}

impl Drawn {
    /// The frame's image (laid out with the curves panel) and its lit cloud pixels.
    pub(super) fn compose(&self, sketch: &Sketch, settings: &FrameSettings) -> (Image, usize) {
        match self {
            Drawn::Counts(hist) => compose(hist, sketch, settings),
            Drawn::Lit(panel) => compose_lit(&panel.alpha, &panel.colour, sketch, settings),
        }
    }
}

/// Frame `i`'s chaos game (2-D, or 3-D through the rig's camera at the frame's time), with what
/// its curves panel draws; a lit frame shaded.
pub(super) fn chaos_frame(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<Chaosed> {
    if let Some(light) = &settings.light {
        let (panel, sketch, stats) = super::light::lit_frame(scene, settings, light, i, reporter)?;
        return Ok(Chaosed {
            index: i,
            drawn: Drawn::Lit(panel),
            sketch,
            stats,
        });
    }
    let (hist, sketch, stats) = count_plain_frame(scene, settings, i, reporter)?;
    Ok(Chaosed {
        index: i,
        drawn: Drawn::Counts(hist),
        sketch,
        stats,
    })
}

/// An unlit frame's histogram (of the settings' share of its chunks) and its sketch.
pub(super) fn count_plain_frame(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    reporter: &dyn Reporter,
) -> Result<(Histogram, Sketch, FrameStats)> {
    if let Some(rig) = &settings.rig {
        let g = super::reported_frame_ifs::<SpaceCurve>(scene, i, reporter)?;
        let (camera, fog) = rig.camera_at(scene.frame_time(i));
        let (hist, stats) = camera_pass(&g.ifs, &camera, fog, settings, i as u64, reporter)?;
        return Ok((hist, Sketch::Space(g.curves, camera), stats));
    }
    let g = super::reported_frame_ifs::<QuadBezier>(scene, i, reporter)?;
    let (hist, stats) = chaos_pass(&g.ifs, settings, i as u64, reporter)?;
    Ok((hist, Sketch::Plane(g.curves), stats))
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
    manifest: crate::output::Manifest,
    manifest_path: &'a Path,
    scene_sha256: &'a str,
    seed: u64,
    video: Option<crate::output::VideoStream>,
}

/// A frame's PNG text chunks: what reproduces it (the scene file's SHA-256, the seed, the
/// frame index) and the nimbus version, as flam3 embeds its genome.
pub(super) fn frame_text(
    scene_sha256: &str,
    seed: u64,
    index: usize,
) -> Vec<(&'static str, String)> {
    let version = env!("CARGO_PKG_VERSION");
    let mut text = vec![("Software", format!("nimbus {version}"))];
    if !scene_sha256.is_empty() {
        text.push(("nimbus-scene-sha256", scene_sha256.to_string()));
    }
    text.push(("nimbus-seed", seed.to_string()));
    text.push(("nimbus-frame", index.to_string()));
    text.push(("nimbus-version", version.to_string()));
    text
}

/// What the encoder thread hands back: the report, and the GIF and video unfinished (the caller
/// commits them only when every frame succeeded).
type Encoded = (
    RenderReport,
    Option<crate::output::GifSequence>,
    Option<crate::output::VideoStream>,
);

/// The encoder thread: tone map and layout, then PNG frames (recorded in the manifest), the GIF
/// and the piped video, in frame order.
fn encode_frames(
    rx: std::sync::mpsc::Receiver<Chaosed>,
    settings: &FrameSettings,
    mut sink: FrameSink<'_>,
    reporter: &dyn Reporter,
) -> Result<Encoded> {
    let out = sink.out;
    let mut report = RenderReport::default();
    let mut gif: Option<crate::output::GifSequence> = None;
    let mut pacer = SavePacer::new();
    for (n, frame) in rx.into_iter().enumerate() {
        let Chaosed {
            index: i,
            drawn,
            sketch,
            mut stats,
        } = frame;
        let t = Instant::now();
        let (image, lit) = drawn.compose(&sketch, settings);
        drop(drawn);
        stats.tone = t.elapsed();
        stats.lit_pixels = lit;
        report.tone += stats.tone;
        let t = Instant::now();
        let name = crate::output::frame_file_name(sink.stem, i);
        let path = out.dir.join(&name);
        let png = if out.png {
            Some(write_png_frame(
                &mut sink, &mut pacer, &name, &path, &image, i,
            )?)
        } else {
            None
        };
        if let Some(video) = sink.video.as_mut() {
            add_video_frame(video, png, &path, &image)?;
        }
        if out.gif {
            let delay = sink.delays.get(n).copied().unwrap_or(2);
            add_gif_frame(&mut gif, sink.gif_path, &image, delay, out.dither)?;
        }
        report.encode += t.elapsed();
        reporter.frame_done(i, &path, &stats);
        if out.png {
            report.frames.push(path);
        }
    }
    if pacer.unsaved {
        sink.manifest.save(sink.manifest_path)?;
    }
    Ok((report, gif, sink.video))
}

/// Pipes a frame into the video: the bytes of its PNG file when one was written, else the image
/// encoded for ffmpeg alone (quick compression and no text chunks: ffmpeg decodes the same
/// pixels either way).
fn add_video_frame(
    video: &mut crate::output::VideoStream,
    png: Option<Vec<u8>>,
    path: &Path,
    image: &crate::pixmap::Image,
) -> Result<()> {
    let bytes = match png {
        Some(bytes) => bytes,
        None => {
            let mut bytes = Vec::new();
            crate::output::encode_image(&mut bytes, path, image, PngCompression::Fast, &[])?;
            bytes
        }
    };
    video.add_png(&bytes)?;
    Ok(())
}

/// When to save the manifest: saving costs at most about 5 % of the time between saves, so a
/// killed render loses the records of only its last few frames, however long the manifest
/// grows.
struct SavePacer {
    last_save: Instant,
    save_cost: Duration,
    unsaved: bool,
}

impl SavePacer {
    fn new() -> Self {
        SavePacer {
            last_save: Instant::now(),
            save_cost: Duration::ZERO,
            unsaved: false,
        }
    }
}

/// Writes frame `i`'s PNG, records it in the manifest and saves the manifest when it is due.
/// Returns the file's bytes.
fn write_png_frame(
    sink: &mut FrameSink<'_>,
    pacer: &mut SavePacer,
    name: &str,
    path: &Path,
    image: &crate::pixmap::Image,
    i: usize,
) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let text = frame_text(sink.scene_sha256, sink.seed, i);
    crate::output::encode_image(&mut bytes, path, image, sink.out.compression, &text)?;
    crate::files::write_file_atomic(path, &bytes)?;
    let hash = crate::output::sha256_hex(&bytes);
    sink.manifest.record(name, sink.keys[&i].clone(), hash);
    pacer.unsaved = true;
    if pacer.last_save.elapsed() > pacer.save_cost * 20 {
        let t = Instant::now();
        sink.manifest.save(sink.manifest_path)?;
        pacer.save_cost = t.elapsed();
        pacer.last_save = Instant::now();
        pacer.unsaved = false;
    }
    Ok(bytes)
}

/// Adds a frame to the GIF, creating it (with the first frame's palette) on the first frame.
fn add_gif_frame(
    gif: &mut Option<crate::output::GifSequence>,
    gif_path: &Path,
    image: &crate::pixmap::Image,
    delay: u16,
    dither: bool,
) -> Result<()> {
    if gif.is_none() {
        let palette = image
            .indexed()
            .map(|ix| ix.palette().to_vec())
            .unwrap_or_default();
        *gif = Some(
            crate::output::GifSequence::create(gif_path, image.width(), image.height(), &palette)?
                .with_dither(dither),
        );
    }
    if let Some(g) = gif.as_mut() {
        g.add(image, delay)?;
    }
    Ok(())
}

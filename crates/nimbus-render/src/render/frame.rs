//! One frame: pooled IFS -> chaos game -> tone map -> layout -> image.

use std::time::{Duration, Instant};

use super::composite::{Look, composite, mono_palette};
use super::density::density_filter;
use super::layout::{Canvas, PanelCurve, draw_panel, plane_panel_curves, space_panel_curves};
use super::target::{CameraView, Fog, PixelView, Target};
use super::{
    ChaosJob, Histogram, Progress, ViewWindow, cloud_panel, histogram_bytes, run_chaos_share,
    thread_pool, tone_map, tone_map_density, tone_map_histogram, white_point,
};
use nimbus_base::pixmap::Image;
use nimbus_base::style::{DensityFilter, Layout, Rgb, ToneMap};
use nimbus_base::{Error, Result};
use nimbus_geom::geom::camera::Camera;
use nimbus_geom::geom::space::SpaceCurveSpec;
use nimbus_geom::geom::{CurveSpec, Ifs, Space, Space3, colour_settle_steps};

/// Settings of one frame, resolved from the scene and the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSettings {
    /// Output width in pixels (the whole image).
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// Supersampling factor per axis (1 = none).
    pub supersample: u32,
    /// Chaos-game points per frame.
    pub points: u64,
    /// The scene's seed.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// Steps each walker discards; `None` derives it from the IFS's contraction rate.
    pub warmup: Option<u32>,
    /// Tone mapping.
    pub tone: ToneMap,
    /// Layout.
    pub layout: Layout,
    /// The world window (shared by both panels).
    pub view: ViewWindow,
    /// Background colour.
    pub background: Rgb,
    /// Foreground colour.
    pub foreground: Rgb,
    /// Memory budget for the histograms, in bytes.
    pub max_memory: u64,
    /// Log tone: 1 scales a pixel's colour as a whole by its brightness, 0 applies the gamma
    /// per channel.
    pub vibrancy: f64,
    /// Density estimation, when on.
    pub density_filter: Option<DensityFilter>,
    /// RGBA (grey-alpha) PNGs whose alpha is the brightness.
    pub transparent: bool,
    /// Bits per PNG channel, 8 or 16.
    pub depth: u8,
    /// Whether the frames may carry colour (some curve's colour differs from another's): the
    /// histogram memory estimate assumes colour sums then.
    pub colour: bool,
    /// A 3-D scene's camera over time (`view` is unused then).
    pub rig: Option<super::CameraRig>,
    /// The light over time, when the cloud is lit as a volume.
    pub light: Option<super::light::LightRig>,
    /// Which of the frame's chunks to draw: the whole frame, or one machine's share of it
    /// (`render --points-shard`), whose histograms `nimbus merge` adds up.
    pub share: super::ChunkShare,
}

impl FrameSettings {
    /// How tone-mapped layers of these settings are composited.
    pub fn look(&self) -> Look {
        Look {
            background: self.background,
            foreground: self.foreground,
            vibrancy: self.vibrancy,
            gamma: match self.tone {
                ToneMap::Log { gamma, .. } => Some(gamma),
                _ => None,
            },
            transparent: self.transparent,
            depth: self.depth,
        }
    }
}

/// What rendering a frame cost and found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameStats {
    /// Time in the chaos game.
    pub chaos: Duration,
    /// Time tone mapping and laying out.
    pub tone: Duration,
    /// Output pixels with any brightness in the cloud panel.
    pub lit_pixels: usize,
    /// Points that landed inside the view.
    pub inside: u64,
    /// Steps discarded per walker.
    pub warmup: u32,
}

/// The default memory budget for histograms: 8 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 8 << 30;

/// Steps after which a walker's starting error has shrunk by 1e-7, from the top Lyapunov
/// exponent, clamped to [16, 100 000].
pub fn warmup_for(ifs: &Ifs) -> u32 {
    warmup_steps(ifs.lyapunov_exponent())
}

/// The warm-up of the walkers of `ifs`, rasters and point lists alike: `given` (the scene's), or
/// [`warmup_steps`] of the IFS's exponent; when the IFS has colours (it is not monochrome), long
/// enough for the walkers' colours to settle too, within half a level of the attractor's.
pub fn walk_warmup<S: Space>(ifs: &Ifs<S>, given: Option<u32>) -> u32 {
    let warmup = given.unwrap_or_else(|| warmup_steps(ifs.lyapunov_exponent()));
    if ifs.is_monochrome() {
        warmup
    } else {
        warmup.max(colour_settle_steps(ifs.min_blend()).min(1_000_000))
    }
}

/// [`warmup_for`] from the exponent itself.
pub fn warmup_steps(lyap: f64) -> u32 {
    if lyap.is_nan() || lyap >= 0.0 {
        return 100_000;
    }
    ((-16.2 / lyap).ceil() as u32).clamp(16, 100_000)
}

/// The histogram memory a frame with these settings allocates: the supersampled cloud panel,
/// once per thread and once merged (`u64::MAX` for rasters too large to address). The budget
/// of [`check_memory`] and `nimbus check`'s report both use it.
pub fn histogram_memory(s: &FrameSettings) -> u64 {
    let (cw, ch, _) = cloud_panel(s.layout, s.width, s.height);
    let ss = u64::from(s.supersample.max(1));
    if let Some(light) = &s.light {
        let pixels = u64::from(cw) * u64::from(ch) * ss * ss;
        return super::light::lit_memory(light.cells(&s.view), pixels, s.threads, s.colour);
    }
    let (rw, rh) = (u64::from(cw) * ss, u64::from(ch) * ss);
    let too_big = rw > u64::from(u32::MAX) / 2 || rh > u64::from(u32::MAX) / 2;
    if too_big {
        u64::MAX
    } else {
        histogram_bytes(rw as u32, rh as u32, s.threads, s.colour)
    }
}

/// The memory a frame's density filter allocates on top of its histograms (0 without one, and
/// for a lit frame, which does not filter): see [`super::density_memory`].
pub fn filter_memory(s: &FrameSettings) -> u64 {
    match (&s.density_filter, &s.light) {
        (Some(f), None) => {
            let (cw, ch, _) = cloud_panel(s.layout, s.width, s.height);
            let ss = s.supersample.max(1);
            let (rw, rh) = (cw.saturating_mul(ss), ch.saturating_mul(ss));
            super::density_memory(rw, rh, ss, f, s.colour)
        }
        _ => 0,
    }
}

/// Checks the memory of these settings (histograms and density filter) against their budget.
///
/// # Errors
/// [`Error::Budget`] with the estimate and the budget it exceeds.
pub fn check_memory(s: &FrameSettings) -> Result<()> {
    if s.width == 0 || s.height == 0 {
        return Err(Error::Usage(format!(
            "canvas size {}x{} is empty",
            s.width, s.height
        )));
    }
    let bytes = histogram_memory(s).saturating_add(filter_memory(s));
    let ss = s.supersample.max(1);
    if bytes > s.max_memory {
        let what = match &s.light {
            Some(l) => format!(
                "a lit frame's volume of {} voxels (light.volume {}) and its view march of a \
                 {}x{} canvas at {}x supersampling with {} threads",
                l.cells(&s.view),
                l.volume,
                s.width,
                s.height,
                ss,
                s.threads
            ),
            None => format!(
                "the histograms{} of a {}x{} canvas at {}x supersampling with {} threads",
                if s.density_filter.is_some() {
                    " and the density filter"
                } else {
                    ""
                },
                s.width,
                s.height,
                ss,
                s.threads
            ),
        };
        return Err(Error::Budget {
            what,
            estimate: human_bytes(bytes),
            limit: human_bytes(s.max_memory),
            budget: nimbus_base::Budget::Memory,
        });
    }
    Ok(())
}

/// Bytes as a short human-readable string.
pub fn human_bytes(b: u64) -> String {
    if b == u64::MAX {
        return "more than 16 EiB".into();
    }
    let (v, unit) = match b {
        b if b >= 1 << 30 => (b as f64 / f64::from(1u32 << 30), "GiB"),
        b if b >= 1 << 20 => (b as f64 / f64::from(1u32 << 20), "MiB"),
        b => (b as f64 / 1024.0, "KiB"),
    };
    format!("{v:.1} {unit}")
}

/// What the curves panel of a frame draws: the 2-D curves, or the space curves and the camera
/// that sees them.
#[derive(Debug, Clone)]
pub enum Sketch {
    /// A 2-D scene's curves, drawn through the view window.
    Plane(Vec<CurveSpec>),
    /// A 3-D scene's curves, projected by the frame's camera.
    Space(Vec<SpaceCurveSpec>, Camera),
}

impl Sketch {
    /// The curves as panel curves of a `w` x `h` panel.
    fn panel_curves(&self, view: &ViewWindow, w: u32, h: u32) -> Vec<PanelCurve> {
        match self {
            Sketch::Plane(curves) => plane_panel_curves(curves, view.world_to_pixel(w, h)),
            Sketch::Space(curves, camera) => space_panel_curves(curves, camera, w, h),
        }
    }
}

/// Renders one frame of the pooled IFS of `curves` (already pooled into `ifs`): the chaos game,
/// then [`compose`].
///
/// # Errors
/// [`Error::Budget`] when the histograms exceed the budget, [`Error::Interrupted`] on
/// cancellation.
pub fn render_frame(
    curves: &[CurveSpec],
    ifs: &Ifs,
    s: &FrameSettings,
    frame: u64,
    progress: &dyn Progress,
) -> Result<(Image, FrameStats)> {
    let (hist, mut stats) = chaos_pass(ifs, s, frame, progress)?;
    let start = Instant::now();
    let (image, lit) = compose(&hist, &Sketch::Plane(curves.to_vec()), s);
    stats.tone = start.elapsed();
    stats.lit_pixels = lit;
    Ok((image, stats))
}

/// The chaos game of one frame of a 2-D scene into its (supersampled) cloud-panel histogram,
/// through the settings' view window. The returned stats have the chaos time, the points inside
/// and the warm-up; tone time and lit pixels are filled in by [`compose`]'s caller.
///
/// # Errors
/// As [`render_frame`].
pub fn chaos_pass(
    ifs: &Ifs,
    s: &FrameSettings,
    frame: u64,
    progress: &dyn Progress,
) -> Result<(Histogram, FrameStats)> {
    draw_frame(ifs, s, frame, progress, |w, h| PixelView {
        world_to_pixel: s.view.world_to_pixel(w, h),
        width: w,
        height: h,
    })
}

/// The chaos game of one frame of a 3-D scene, seen by `camera` with optional `fog`, as
/// [`chaos_pass`].
///
/// # Errors
/// As [`render_frame`].
pub fn camera_pass(
    ifs: &Ifs<Space3>,
    camera: &Camera,
    fog: Option<Fog>,
    s: &FrameSettings,
    frame: u64,
    progress: &dyn Progress,
) -> Result<(Histogram, FrameStats)> {
    draw_frame(ifs, s, frame, progress, |w, h| CameraView {
        projection: camera.projection(w, h),
        fog,
        width: w,
        height: h,
    })
}

/// The chaos game of one frame into the target that `target(width, height)` makes for the
/// supersampled cloud panel: the memory check, the warm-up (contraction and colour), the run and
/// its stats, the same for every space.
fn draw_frame<T: Target>(
    ifs: &Ifs<T::Space>,
    s: &FrameSettings,
    frame: u64,
    progress: &dyn Progress,
    target: impl FnOnce(u32, u32) -> T,
) -> Result<(Histogram, FrameStats)> {
    check_memory(s)?;
    let ss = s.supersample.max(1);
    let (cw, ch, _) = cloud_panel(s.layout, s.width, s.height);
    let colour = !ifs.is_monochrome();
    let warmup = walk_warmup(ifs, s.warmup);
    let start = Instant::now();
    let job = ChaosJob {
        maps: ifs.maps(),
        probabilities: ifs.probabilities(),
        target: target(cw * ss, ch * ss),
        points: s.points,
        warmup,
        seed: s.seed,
        frame,
        threads: s.threads,
        colours: colour.then(|| ifs.colour_maps()),
    };
    let hist = run_chaos_share(&job, s.share, progress)?;
    let stats = FrameStats {
        chaos: start.elapsed(),
        inside: hist.total(),
        warmup,
        ..FrameStats::default()
    };
    Ok((hist, stats))
}

/// Tone-maps a frame's histogram and lays out the image (with the curves panel in
/// side-by-side layout). Returns the image and the number of lit cloud pixels.
///
/// A grey frame (no colour sums, no density filter, 8-bit opaque output) is a brightness ramp
/// from the background to the foreground, indexed, as it always was; any other frame goes
/// through [`composite`].
pub fn compose(hist: &Histogram, curves: &Sketch, s: &FrameSettings) -> (Image, usize) {
    on_frame_threads(s.threads, || compose_on(hist, curves, s))
}

/// Runs `f` on the frame's pool of `threads` threads, so the tone map's parallel passes use as
/// many threads as the chaos game did (never the whole machine behind `--threads 1`'s back);
/// on the calling thread only when no pool can be started (the passes then run there too).
fn on_frame_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    match thread_pool(threads.max(1)) {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// [`compose`] on the current rayon pool.
fn compose_on(hist: &Histogram, curves: &Sketch, s: &FrameSettings) -> (Image, usize) {
    let look = s.look();
    let plain = hist.colour.is_none() && s.density_filter.is_none() && !look.needs_samples();
    if plain {
        let cloud = tone_map(hist, s.supersample.max(1), &s.tone);
        let lit = lit_pixels(&cloud);
        let (values, _) = lay_out(&cloud, None, curves, s);
        let palette = mono_palette(&look);
        let image = Image::from_levels(levels(&values), s.width, s.height, palette);
        return (image, lit);
    }
    let layer = match &s.density_filter {
        Some(f) => {
            let density = density_filter(hist, s.supersample, f);
            tone_map_density(&density, s.supersample, &s.tone, white_point(hist))
        }
        None => tone_map_histogram(hist, s.supersample, &s.tone),
    };
    let lit = lit_pixels(&layer.alpha);
    let (alpha, colours) = lay_out(&layer.alpha, layer.colour.as_deref(), curves, s);
    let image = composite(&alpha, colours.as_deref(), s.width, s.height, &look);
    (image, lit)
}

/// Lays out a lit frame's cloud panel (opacity and display-linear colour, see
/// [`super::light::tone_lit`]) with the curves panel in side-by-side layout, and composites it.
/// Returns the image and the number of cloud pixels with any opacity.
pub fn compose_lit(
    alpha: &[f32],
    colour: &[[f32; 3]],
    curves: &Sketch,
    s: &FrameSettings,
) -> (Image, usize) {
    // The panel's colours are already tone-mapped: shown as they are, with no vibrancy mix.
    let look = Look {
        gamma: None,
        ..s.look()
    };
    let lit = alpha.iter().filter(|&&v| v > 0.0).count();
    let (alpha, colours) = lay_out(alpha, Some(colour), curves, s);
    let image = on_frame_threads(s.threads, || {
        composite(&alpha, colours.as_deref(), s.width, s.height, &look)
    });
    (image, lit)
}

/// The cloud pixels with any brightness (in parallel on the frame's pool).
fn lit_pixels(values: &[f32]) -> usize {
    use rayon::prelude::*;
    values.par_iter().filter(|&&v| v > 0.0).count()
}

/// Brightness values as ramp levels.
fn levels(values: &[f32]) -> Vec<u8> {
    use rayon::prelude::*;
    values
        .par_iter()
        .map(|&v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
        .collect()
}

/// The whole image's brightness (and colours, when the cloud has colours or the curves panel
/// is drawn in colour) from the cloud panel's.
fn lay_out(
    cloud: &[f32],
    colours: Option<&[[f32; 3]]>,
    sketch: &Sketch,
    s: &FrameSettings,
) -> (Vec<f32>, Option<Vec<[f32; 3]>>) {
    let (cw, ch, x0) = cloud_panel(s.layout, s.width, s.height);
    match s.layout {
        Layout::Cloud => (cloud.to_vec(), colours.map(<[_]>::to_vec)),
        Layout::SideBySide => {
            let mut canvas = Canvas::new(s.width, s.height);
            let panel_w = s.width / 2;
            let neutral = s.foreground.to_linear();
            let curves = sketch.panel_curves(&s.view, panel_w, ch);
            let left = draw_panel(&curves, neutral, panel_w, ch);
            canvas.pen = neutral.map(|v| v as f32);
            canvas.blit(&left.values, Some(&left.colours), panel_w, 0);
            canvas.blit(cloud, colours, cw, x0);
            canvas.divider(x0);
            let coloured = colours.is_some() || curves.iter().any(|c| c.colours != [neutral; 2]);
            (canvas.values, coloured.then_some(canvas.colours))
        }
    }
}

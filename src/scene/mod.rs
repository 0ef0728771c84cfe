//! Scene files: RON or TOML (by extension), parsed and validated into a [`Scene`] whose every
//! frame can be rendered. Parse and validation errors are [`SceneError`]s with file, span and
//! hint. The schema is documented in `docs/scene-format.md`.

mod diagnostic;
mod raw;
mod summary;
mod validate;

pub use diagnostic::{SceneError, line_col, suggest};
pub use raw::{RawJob, ToneKind};
pub use summary::{CurveSummary, Summary, summarize};

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec2;

use crate::geom::{CurveSpec, GeomError, Ifs, QuadBezier};
use crate::render::{DensityFilter, Layout, Rgb, ToneMap, ViewWindow, cloud_panel};
use crate::timeline::Track;
use crate::{Error, Result};

/// The scene file syntax.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Syntax {
    /// Rusty Object Notation (`.ron`).
    Ron,
    /// TOML (`.toml`).
    Toml,
}

impl Syntax {
    /// The syntax for a file name, by extension.
    pub fn from_path(path: &Path) -> Option<Syntax> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "ron" => Some(Syntax::Ron),
            "toml" => Some(Syntax::Toml),
            _ => None,
        }
    }
}

/// The output image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanvasSpec {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Background colour.
    pub background: Rgb,
    /// Foreground colour.
    pub foreground: Rgb,
    /// Supersampling factor per axis.
    pub supersample: u32,
    /// Layout.
    pub layout: Layout,
    /// RGBA output (alpha = brightness).
    pub transparent: bool,
    /// Bits per PNG channel, 8 or 16.
    pub depth: u8,
}

/// How the world window is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewSpec {
    /// Fitted to the attractor over the whole animation, with a margin (fraction of its size).
    Auto {
        /// Margin on each side.
        margin: f64,
    },
    /// Centre and width; the height follows the panel's aspect ratio.
    Window {
        /// Centre.
        centre: DVec2,
        /// Width in world units.
        width: f64,
    },
    /// Explicit bounds, widened to the panel's aspect ratio about their centre.
    Bounds {
        /// Lower-left corner.
        min: DVec2,
        /// Upper-right corner.
        max: DVec2,
    },
}

/// Chaos game and tone map settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSpec {
    /// Points per frame.
    pub points: u64,
    /// Seed.
    pub seed: u64,
    /// Tone map.
    pub tone: ToneMap,
    /// Walker warm-up steps (`None`: derived from the IFS).
    pub warmup: Option<u32>,
    /// Log tone map: 1 scales each pixel's colour as a whole, 0 applies the gamma per channel.
    pub vibrancy: f64,
    /// Density estimation, when on.
    pub density_filter: Option<DensityFilter>,
}

/// One animated curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveTrack {
    /// Unique name.
    pub name: String,
    /// Relative selection weight.
    pub weight: f64,
    /// Blend of the colour maps, in (0, 1].
    pub blend: f64,
    /// Keyframes, resolved (copies expanded, omitted properties filled in).
    pub track: Track,
}

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Where it was read from (names outputs and diagnostics).
    pub path: PathBuf,
    /// Output image.
    pub canvas: CanvasSpec,
    /// World window.
    pub view: ViewSpec,
    /// Rendering.
    pub render: RenderSpec,
    /// Frames per second.
    pub fps: f64,
    /// Duration in seconds.
    pub duration: f64,
    /// The curves.
    pub curves: Vec<CurveTrack>,
    /// Segmentation jobs (reserved).
    pub jobs: Vec<RawJob>,
}

/// Reads and validates a scene file.
///
/// # Errors
/// [`Error::Read`] when the file cannot be read, [`Error::Scene`] for anything wrong inside it.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(parse_scene(&text, path)?)
}

/// Parses and validates scene text; `path` picks the syntax by extension and names diagnostics.
///
/// # Errors
/// A [`SceneError`] pointing into `text`.
pub fn parse_scene(text: &str, path: &Path) -> Result<Scene, SceneError> {
    let shared: Arc<str> = text.into();
    let raw = match Syntax::from_path(path) {
        Some(Syntax::Ron) => ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str::<raw::RawScene>(text)
            .map_err(|e| diagnostic::from_ron(path, shared.clone(), &e))?,
        Some(Syntax::Toml) => toml::from_str::<raw::RawScene>(text)
            .map_err(|e| diagnostic::from_toml(path, shared.clone(), &e))?,
        None => {
            return Err(SceneError::new(
                path,
                shared,
                None,
                "unknown scene format: the file name must end in .ron or .toml",
            ));
        }
    };
    validate::validate(raw, path, shared)
}

impl Scene {
    /// The scene file's stem, which names its outputs.
    pub fn stem(&self) -> String {
        self.path
            .file_stem()
            .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned())
    }

    /// Number of frames: `round(duration * fps) + 1`, both ends included.
    pub fn frame_count(&self) -> usize {
        (self.duration * self.fps).round() as usize + 1
    }

    /// Time of frame `i`: `i / fps`, except that the last frame sits exactly at the duration.
    pub fn frame_time(&self, i: usize) -> f64 {
        if i + 1 >= self.frame_count() {
            self.duration
        } else {
            i as f64 / self.fps
        }
    }

    /// The frame nearest to time `t`.
    pub fn nearest_frame(&self, t: f64) -> usize {
        ((t * self.fps).round().max(0.0) as usize).min(self.frame_count() - 1)
    }

    /// Whether any frame can carry colour: some keyframe of some curve gives a map a colour
    /// other than another map's (a scene in one colour renders as a grey ramp to it).
    pub fn has_colour(&self) -> bool {
        let mut all = self
            .curves
            .iter()
            .flat_map(|c| c.track.states().iter().flat_map(|s| s.colours));
        let first = all.next();
        all.any(|c| Some(c) != first)
    }

    /// The curves at time `t`, with warnings for clamped u values.
    pub fn curves_at(&self, t: f64) -> (Vec<CurveSpec>, Vec<String>) {
        let mut warnings = Vec::new();
        let curves = self
            .curves
            .iter()
            .map(|c| {
                let s = c.track.sample(t);
                if s.u_clamped {
                    warnings.push(format!(
                        "curve '{}' at t = {t:.3} s: the smooth spline carries u out of (0, 1); \
                         clamped to {:.3}",
                        c.name, s.state.u
                    ));
                }
                let [p0, p1, p2] = s.state.points;
                CurveSpec {
                    name: c.name.clone(),
                    curve: QuadBezier::new(p0, p1, p2),
                    u: s.state.u,
                    weight: c.weight,
                    colours: s.state.colours,
                    blend: c.blend,
                }
            })
            .collect();
        (curves, warnings)
    }

    /// The curves and their pooled, convergence-checked IFS at frame `i`, with warnings.
    ///
    /// # Errors
    /// [`GeomError::AtFrame`] naming the frame and its time when the IFS cannot be built or
    /// diverges.
    pub fn frame_ifs(&self, i: usize) -> Result<(Vec<CurveSpec>, Ifs, Vec<String>), GeomError> {
        let time = self.frame_time(i);
        let at = |e: GeomError| GeomError::AtFrame {
            frame: i,
            time,
            source: Box::new(e),
        };
        let (curves, mut warnings) = self.curves_at(time);
        let ifs = Ifs::pool(&curves).map_err(at)?;
        ifs.check_convergence().map_err(at)?;
        warnings.extend(
            ifs.warnings()
                .into_iter()
                .map(|w| format!("t = {time:.3} s: {w}")),
        );
        Ok((curves, ifs, warnings))
    }

    /// The world window for a `width` x `height` image in `layout`, fixed over the
    /// whole animation. `Auto` samples the attractor of up to 64 frames spread over the
    /// animation (and, side by side, the control polygons too, which the curves panel draws).
    ///
    /// # Errors
    /// As [`Scene::frame_ifs`] for the sampled frames.
    pub fn resolve_view(
        &self,
        width: u32,
        height: u32,
        layout: Layout,
    ) -> Result<ViewWindow, GeomError> {
        let (pw, ph, _) = cloud_panel(layout, width, height);
        let (pw, ph) = (pw.max(1), ph.max(1));
        match self.view {
            ViewSpec::Window { centre, width } => {
                Ok(ViewWindow::from_centre_width(centre, width, pw, ph))
            }
            ViewSpec::Bounds { min, max } => Ok(ViewWindow::fit(min, max, 0.0, pw, ph)),
            ViewSpec::Auto { margin } => {
                let n = self.frame_count();
                let picks = n.min(64);
                let mut lo = DVec2::splat(f64::INFINITY);
                let mut hi = DVec2::splat(f64::NEG_INFINITY);
                for j in 0..picks {
                    let i = if picks == 1 {
                        0
                    } else {
                        j * (n - 1) / (picks - 1)
                    };
                    let (curves, ifs, _) = self.frame_ifs(i)?;
                    for p in ifs.sample_points(4000, self.render.seed) {
                        lo = lo.min(p);
                        hi = hi.max(p);
                    }
                    if layout == Layout::SideBySide {
                        for c in &curves {
                            for p in c.curve.points() {
                                lo = lo.min(p);
                                hi = hi.max(p);
                            }
                        }
                    }
                }
                if !(lo.is_finite() && hi.is_finite()) {
                    lo = DVec2::splat(-1.0);
                    hi = DVec2::splat(1.0);
                }
                Ok(ViewWindow::fit(lo, hi, margin, pw, ph))
            }
        }
    }
}

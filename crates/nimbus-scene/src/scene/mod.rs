//! Scene files: RON or TOML (by extension), parsed and validated into a [`Scene`] whose every
//! frame can be rendered. Parse and validation errors are [`SceneError`]s with file, span and
//! hint. The schema is documented in `docs/scene-format.md`.

mod diagnostic;
mod job;
mod light;
mod measure_job;
mod plain_words;
mod raw;
mod scatter;
mod space;
mod spans;
mod tracks;
mod validate;
mod wind;

pub use diagnostic::{SceneError, line_col};
pub use job::{
    DEFAULT_BOTTOM_UP_K, Finite, Job, JobSpec, MeshSource, MethodName, SYNTHETIC_MOLAR,
    SegmentCount,
};
pub use light::{LightFields, LightKeyframe, LightSpec};
pub use measure_job::{JobEntry, MeasureJob, MeasureJobError, MeasureJobSpec};
pub use raw::{
    LimitError, MAX_FPS, MAX_POINTS, MAX_SIDE, MIN_FOV, MIN_FPS, ToneKind, check_points, check_size,
};
pub use scatter::Scatter;
pub use spans::SpanIndex;
pub use validate::job_error;
pub use wind::Wind;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec2;

use nimbus_base::style::{DensityFilter, Layout, Rgb, ToneMap};
use nimbus_base::{Error, Result};
use nimbus_geom::timeline::Track;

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
    /// Whether the curve is a cubic (four control points; 3-D scenes only).
    pub cubic: bool,
    /// Keyframes, resolved (copies expanded, omitted properties filled in).
    pub track: Track,
    /// Seeded, jittered copies beside the curve (turbulence), sharing its weight.
    pub scatter: Option<Scatter>,
}

/// A camera's fields as a scene writes them, at the camera itself or at a keyframe: `None` where
/// not given.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CameraFields {
    /// The point at the image centre.
    pub target: Option<glam::DVec3>,
    /// Degrees around +z (0 looks from -y).
    pub azimuth: Option<f64>,
    /// Degrees above the x-y plane.
    pub elevation: Option<f64>,
    /// Distance from the target to the eye.
    pub distance: Option<f64>,
    /// Horizontal field of view in degrees (0: orthographic).
    pub fov: Option<f64>,
    /// Orthographic: world units across the image.
    pub width: Option<f64>,
    /// Distance over which a point's weight halves.
    pub fog: Option<f64>,
}

/// A camera keyframe: the fields it sets from its time on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraKeyframe {
    /// Time in seconds.
    pub time: f64,
    /// The fields it sets (the others hold from the keyframe before).
    pub fields: CameraFields,
    /// Interpolation from the previous keyframe into this one.
    pub ease: nimbus_geom::timeline::Ease,
}

/// The camera of a 3-D scene as written. `None` fields are fitted to the attractor (target,
/// distance, width), at their defaults (azimuth, elevation, fov) or off (fog); the pipeline
/// resolves them once for the whole animation.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraSpec {
    /// The camera's own fields.
    pub fields: CameraFields,
    /// Keyframes, in increasing time.
    pub keyframes: Vec<CameraKeyframe>,
    /// Seconds per turn of the azimuth over the whole animation.
    pub revolution: Option<f64>,
}

/// The document a scene was parsed from, kept whole so that no later stage reads the file again
/// (it may have changed or gone since): its text, its hash and where things are written in it.
#[derive(Debug, Clone)]
pub struct SceneSource {
    text: Arc<str>,
    sha256: String,
    spans: SpanIndex,
}

impl SceneSource {
    /// The text (without a leading byte-order mark), which diagnostics quote.
    pub fn text(&self) -> &Arc<str> {
        &self.text
    }

    /// The SHA-256 (lowercase hex) of the text as given, a byte-order mark included: for a
    /// scene read with [`load_scene`], the hash of the file's bytes.
    pub fn sha256(&self) -> &str {
        &self.sha256
    }

    /// Where the curves' names and copies are written in [`SceneSource::text`].
    pub fn spans(&self) -> &SpanIndex {
        &self.spans
    }
}

/// A validated scene: every frame can be rendered. Read one with [`load_scene`] or
/// [`parse_scene`], or assemble one with [`Scene::new`].
#[derive(Debug, Clone)]
pub struct Scene {
    path: PathBuf,
    /// `None` for a scene assembled in code.
    source: Option<SceneSource>,
    canvas: CanvasSpec,
    view: ViewSpec,
    render: RenderSpec,
    fps: f64,
    duration: f64,
    curves: Vec<CurveTrack>,
    jobs: Vec<Job>,
    measure_jobs: Vec<MeasureJob>,
    camera: Option<CameraSpec>,
    light: Option<LightSpec>,
    wind: Option<Wind>,
}

/// A scene's timing: frames per second and duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Frames per second (> 0).
    pub fps: f64,
    /// Duration in seconds (>= 0).
    pub duration: f64,
}

/// Why a scene file cannot be loaded: it cannot be read, or something inside it is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file cannot be read (or another failure shared by every layer).
    #[error(transparent)]
    Base(#[from] Error),
    /// The text does not parse or validate; the payload carries the span for diagnostics.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Reads and validates a scene file.
///
/// # Errors
/// [`LoadError::Base`] with [`Error::Read`] when the file cannot be read, [`LoadError::Scene`]
/// for anything wrong inside it.
pub fn load_scene(path: &Path) -> Result<Scene, LoadError> {
    let text =
        nimbus_base::files::read_input_text(path, nimbus_base::files::MAX_SCENE_BYTES, "scene")
            .map_err(|source| Error::Read {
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
    use serde::Deserialize;
    let sha256 = {
        use sha2::Digest;
        let digest = sha2::Sha256::digest(text.as_bytes());
        digest
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<String>()
    };
    // A UTF-8 byte-order mark (some Windows editors write one) is not part of the scene.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let shared: Arc<str> = text.into();
    let (raw, spans) = match Syntax::from_path(path) {
        Some(Syntax::Ron) => {
            let raw = ron::Options::default()
                .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
                .from_str::<raw::RawScene>(text)
                .map_err(|e| diagnostic::from_ron(path, shared.clone(), &e))?;
            (raw, SpanIndex::ron(text))
        }
        Some(Syntax::Toml) => {
            // One parse gives both the spans and the document serde reads (what
            // `toml::from_str` does, with the parsed table kept long enough to index it).
            let to_error = |e: toml::de::Error| diagnostic::from_toml(path, shared.clone(), &e);
            let document = toml::de::DeTable::parse(text).map_err(to_error)?;
            let spans = SpanIndex::toml(document.get_ref());
            let raw = raw::RawScene::deserialize(toml::de::Deserializer::from(document))
                .map_err(to_error)?;
            (raw, spans)
        }
        None => {
            return Err(SceneError::new(
                path,
                shared,
                None,
                "unknown scene format: the file name must end in .ron or .toml",
            ));
        }
    };
    let source = SceneSource {
        text: shared,
        sha256,
        spans,
    };
    validate::validate(raw, path, source)
}

impl Scene {
    /// A scene from parts already checked by the caller (no jobs).
    ///
    /// # Errors
    /// [`Error::Usage`] when the timing is not positive and finite, there are no curves, or
    /// the canvas is empty.
    pub fn new(
        path: PathBuf,
        canvas: CanvasSpec,
        view: ViewSpec,
        render: RenderSpec,
        timing: Timing,
        curves: Vec<CurveTrack>,
    ) -> Result<Scene> {
        let Timing { fps, duration } = timing;
        if !(fps.is_finite() && fps > 0.0 && duration.is_finite() && duration >= 0.0) {
            return Err(Error::Usage(format!(
                "a scene needs fps > 0 and a duration >= 0, got {fps} fps over {duration} s"
            )));
        }
        if curves.is_empty() || canvas.width == 0 || canvas.height == 0 {
            return Err(Error::Usage(
                "a scene needs at least one curve and a canvas of at least 1x1".into(),
            ));
        }
        Ok(Scene {
            path,
            source: None,
            canvas,
            view,
            render,
            fps,
            duration,
            curves,
            jobs: Vec::new(),
            measure_jobs: Vec::new(),
            camera: None,
            light: None,
            wind: None,
        })
    }

    /// The scene's light, when its cloud is lit as a volume.
    pub fn light(&self) -> Option<&LightSpec> {
        self.light.as_ref()
    }

    /// The wind's shear at time `t`: 0 without a `wind`.
    pub fn shear_at(&self, t: f64) -> f64 {
        self.wind.as_ref().map_or(0.0, |w| w.shear_at(t))
    }

    /// The same scene lit by `light` (or unlit, with `None`).
    #[must_use]
    pub fn with_light(mut self, light: Option<LightSpec>) -> Scene {
        self.light = light;
        self
    }

    /// Where it was read from (names outputs and diagnostics).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The document it was parsed from; `None` for a scene assembled with [`Scene::new`].
    pub fn source(&self) -> Option<&SceneSource> {
        self.source.as_ref()
    }

    /// The output image.
    pub fn canvas(&self) -> CanvasSpec {
        self.canvas
    }

    /// How the world window is chosen.
    pub fn view(&self) -> ViewSpec {
        self.view
    }

    /// Chaos game and tone map settings.
    pub fn render(&self) -> RenderSpec {
        self.render
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Duration in seconds.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The curves, in the order their maps are pooled.
    pub fn curves(&self) -> &[CurveTrack] {
        &self.curves
    }

    /// The segmentation jobs, checked.
    pub fn jobs(&self) -> &[Job] {
        &self.jobs
    }

    /// The measure jobs, checked.
    pub fn measure_jobs(&self) -> &[MeasureJob] {
        &self.measure_jobs
    }

    /// The camera, for a 3-D scene (one whose points have three coordinates); `None` for a
    /// 2-D scene.
    pub fn camera(&self) -> Option<&CameraSpec> {
        self.camera.as_ref()
    }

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
}

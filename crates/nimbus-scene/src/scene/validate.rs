//! Cross-field validation: what serde cannot check value by value (names, references, keyframe
//! order, which view fields go together), turning a raw scene into a [`Scene`].

use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use super::job::{Job, JobSpec, SYNTHETIC_MOLAR};
use super::measure_job::{JobEntry, MeasureJob};
use super::raw::{Colour, ColourPair, RawDensityFilter, RawScene, RawView, ToneKind};
use super::{CanvasSpec, RenderSpec, Scene, SceneError, ViewSpec};
use nimbus_base::style::{DensityFilter, Rgb, ToneMap};
use nimbus_mesh::segment::SegmentError;

/// Default output size.
pub(super) const DEFAULT_SIZE: (u32, u32) = (800, 600);
/// Default points per frame.
pub(super) const DEFAULT_POINTS: u64 = 1_000_000;
/// The most warm-up steps a scene may ask of each walker (ten times the derived maximum).
pub(super) const MAX_WARMUP: u32 = 1_000_000;
/// Default frames per second.
pub(super) const DEFAULT_FPS: f64 = 24.0;
/// Default split parameter (the paper gives none).
pub(super) const DEFAULT_U: f64 = 0.5;
/// Default blend of a curve's colour maps.
pub(super) const DEFAULT_BLEND: f64 = 0.5;
/// Default margin of the automatic view.
pub(super) const DEFAULT_MARGIN: f64 = 0.05;

pub(super) struct Ctx<'a> {
    path: &'a Path,
    text: Arc<str>,
    /// Where the curves' names are written (empty for a [`job_error`]).
    pub(super) spans: &'a super::SpanIndex,
    /// The colour of curves that name none (linear light).
    pub(super) foreground: [f64; 3],
}

impl Ctx<'_> {
    pub(super) fn err(&self, span: Option<Range<usize>>, msg: impl Into<String>) -> SceneError {
        SceneError::new(self.path, self.text.clone(), span, msg)
    }

    /// The `nth` (0-based) occurrence of `"word"` (or `'word'`) given as the value of `key`
    /// (`key: "word"` in RON, `key = "word"` in TOML).
    pub(super) fn value_of(&self, key: &str, word: &str, nth: usize) -> Option<Range<usize>> {
        let mut found = Vec::new();
        for q in ['"', '\''] {
            let needle = format!("{q}{word}{q}");
            for (i, m) in self.text.match_indices(&needle) {
                let before = self.text[..i].trim_end();
                let Some(before) = before
                    .strip_suffix(':')
                    .or_else(|| before.strip_suffix('='))
                else {
                    continue;
                };
                let before = before.trim_end();
                let boundary = before.len() >= key.len()
                    && before.ends_with(key)
                    && before[..before.len() - key.len()]
                        .chars()
                        .next_back()
                        .is_none_or(|c| !c.is_alphanumeric() && c != '_');
                if boundary {
                    found.push(i..i + m.len());
                }
            }
        }
        found.sort_by_key(|r| r.start);
        found.into_iter().nth(nth)
    }

    /// The occurrence of a bare key nearest to byte `pos` (before or after it).
    pub(super) fn key_near(&self, key: &str, pos: usize) -> Option<Range<usize>> {
        let mut from = 0;
        let mut best: Option<Range<usize>> = None;
        while let Some(r) = self.key(key, from) {
            from = r.end;
            if best
                .as_ref()
                .is_none_or(|b| r.start.abs_diff(pos) < b.start.abs_diff(pos))
            {
                best = Some(r);
            }
        }
        best
    }

    /// Where a TOML table header `[name]` starts.
    pub(super) fn table(&self, name: &str) -> Option<usize> {
        self.text.find(&format!("[{name}]"))
    }

    /// The `n`-th (0-based) occurrence of a bare key after `from`: keyframe `n`'s `time`, say,
    /// counted from where its curve or camera is written.
    pub(super) fn nth_key(&self, key: &str, from: usize, n: usize) -> Option<Range<usize>> {
        let mut found = self.key(key, from)?;
        for _ in 0..n {
            found = self.key(key, found.end)?;
        }
        Some(found)
    }

    /// The first occurrence of a bare key (`key:` in RON, `key =` in TOML) after `from`.
    pub(super) fn key(&self, key: &str, from: usize) -> Option<Range<usize>> {
        let text = &self.text[from.min(self.text.len())..];
        text.match_indices(key)
            .find(|(i, _)| {
                let before_ok = text[..*i]
                    .chars()
                    .next_back()
                    .is_none_or(|c| !c.is_alphanumeric() && c != '_');
                let after = text[i + key.len()..].trim_start();
                before_ok && (after.starts_with(':') || after.starts_with('='))
            })
            .map(|(i, _)| from + i..from + i + key.len())
    }
}

/// A block written once with keyframes of its own fields (`light`, `wind`): where it is
/// written, and its keyframes' times checked the same way for every such block.
pub(super) struct Keyed<'c, 'a> {
    cx: &'c Ctx<'a>,
    block: &'static str,
    at: usize,
}

impl<'c, 'a> Keyed<'c, 'a> {
    /// The block `block`, refusing `time` and `ease` on the block itself (they belong in a
    /// keyframe).
    pub(super) fn new(
        cx: &'c Ctx<'a>,
        block: &'static str,
        time: bool,
        ease: bool,
    ) -> Result<Self, SceneError> {
        let at = cx
            .key(block, 0)
            .map(|r| r.start)
            .or_else(|| cx.table(block))
            .unwrap_or(0);
        if time || ease {
            let key = if time { "time" } else { "ease" };
            return Err(cx.err(
                cx.key(key, at),
                format!(
                    "`{block}.{key}` belongs in a keyframe: write `keyframes: [(time: T, ...)]` \
                     inside `{block}`"
                ),
            ));
        }
        Ok(Keyed { cx, block, at })
    }

    /// An error at the first `key` after the block's start.
    pub(super) fn err_at(&self, key: &str, msg: impl Into<String>) -> SceneError {
        self.cx.err(self.cx.key(key, self.at), msg)
    }

    /// An error at keyframe `k` (its `time`).
    pub(super) fn err_in(&self, k: usize, msg: impl Into<String>) -> SceneError {
        let span = self
            .cx
            .nth_key("time", self.at, k)
            .or_else(|| self.cx.key("keyframes", self.at));
        self.cx.err(span, msg)
    }

    /// The keyframes' times, each given and each after the one before.
    pub(super) fn times(
        &self,
        times: impl IntoIterator<Item = Option<f64>>,
    ) -> Result<Vec<f64>, SceneError> {
        let mut out: Vec<f64> = Vec::new();
        for (k, t) in times.into_iter().enumerate() {
            let block = self.block;
            let Some(t) = t else {
                return Err(self.err_at("keyframes", format!("{block} keyframe {k} has no `time`")));
            };
            if let Some(&last) = out.last().filter(|&&last| t <= last) {
                return Err(self.err_in(
                    k,
                    format!(
                        "{block} keyframe {k} at t = {t} s does not come after the previous one \
                         at t = {last} s; keyframe times must increase"
                    ),
                ));
            }
            out.push(t);
        }
        Ok(out)
    }
}

pub(super) fn validate(
    raw: RawScene,
    path: &Path,
    source: super::SceneSource,
) -> Result<Scene, SceneError> {
    let foreground = raw.canvas.foreground.map_or(Rgb::WHITE, |c| c.0);
    let cx = Ctx {
        path,
        text: source.text.clone(),
        spans: &source.spans,
        foreground: foreground.to_linear(),
    };
    let canvas = CanvasSpec {
        width: raw.canvas.size.map_or(DEFAULT_SIZE.0, |s| s.0),
        height: raw.canvas.size.map_or(DEFAULT_SIZE.1, |s| s.1),
        background: raw.canvas.background.map_or(Rgb::BLACK, |c| c.0),
        foreground,
        supersample: raw.canvas.supersample.map_or(2, |s| s.0),
        layout: raw.canvas.layout.unwrap_or_default(),
        transparent: raw.canvas.transparent.unwrap_or(false),
        depth: raw.canvas.depth.map_or(8, |d| d.0),
    };
    let view = view(&cx, &raw.view)?;
    let r = &raw.render;
    let points = r.points.unwrap_or(DEFAULT_POINTS);
    if let Err(e) = super::raw::check_points(points) {
        return Err(cx.err(cx.key("points", 0), format!("render.{e}")));
    }
    if let Some(w) = r.warmup.filter(|&w| w > MAX_WARMUP) {
        return Err(cx.err(
            cx.key("warmup", 0),
            format!(
                "render.warmup must be at most {MAX_WARMUP} steps (every walker of every chunk \
                 discards them; the derived warm-up is at most 100000), got {w}"
            ),
        ));
    }
    let tone = match r.tone.unwrap_or(ToneKind::Log) {
        ToneKind::Points => ToneMap::Points,
        ToneKind::Density => ToneMap::Density {
            floor: r.floor.map_or(0.2, |f| f.0),
            saturation: r.saturation,
        },
        ToneKind::Log => ToneMap::Log {
            exposure: r.exposure.map_or(1.0, |e| e.0),
            gamma: r.gamma.map_or(2.2, |g| g.0),
        },
    };
    let render = RenderSpec {
        points,
        seed: r.seed.unwrap_or(0),
        tone,
        warmup: r.warmup,
        vibrancy: r.vibrancy.map_or(1.0, |v| v.0),
        density_filter: r
            .density_filter
            .map(|f| density_filter(&cx, f))
            .transpose()?,
    };
    // A scene of segmentation jobs alone needs no cloud; a scene with neither draws nothing.
    if raw.curves.is_empty() && raw.jobs.is_empty() {
        return Err(cx.err(
            cx.key("curves", 0),
            "the scene has no curves: a cloud needs at least one curve (or give it `jobs`)",
        ));
    }
    let (space, camera) = super::space::space_and_camera(&cx, &raw)?;
    let curves = super::tracks::curves(&cx, &raw.curves, space)?;
    let light = super::light::light(&cx, raw.light.as_ref(), space)?;
    // Without a duration the animation lasts until the last keyframe of anything that moves:
    // a camera or light keyframe after the curves' last one is honoured, not dropped.
    let camera_keys = camera
        .iter()
        .flat_map(|c| c.keyframes.iter().map(|k| k.time));
    let light_keys = light
        .iter()
        .flat_map(|l| l.keyframes.iter().map(|k| k.time));
    let last_key = curves
        .iter()
        .filter_map(|c| c.track.times().last().copied())
        .chain(camera_keys)
        .chain(light_keys)
        .fold(0.0, f64::max);
    let fps = raw.timeline.fps.map_or(DEFAULT_FPS, |f| f.0);
    let duration = raw.timeline.duration.map_or(last_key, |d| d.0);
    if duration * fps > 1e6 {
        return Err(cx.err(
            cx.key("duration", 0).or_else(|| cx.key("fps", 0)),
            format!("{duration} s at {fps} fps is over a million frames"),
        ));
    }
    let wind = super::wind::wind(&cx, raw.wind.as_ref())?;
    let (jobs, measure_jobs) = jobs(&cx, path, raw.jobs)?;
    Ok(Scene {
        path: path.to_path_buf(),
        source: Some(source),
        canvas,
        view,
        render,
        fps,
        duration,
        curves,
        jobs,
        measure_jobs,
        camera,
        light,
        wind,
    })
}

/// The density filter's radii, checked: 0 <= min_radius <= max_radius.
fn density_filter(cx: &Ctx<'_>, f: RawDensityFilter) -> Result<DensityFilter, SceneError> {
    let d = DensityFilter::default();
    let filter = DensityFilter {
        max_radius: f.max_radius.map_or(d.max_radius, |r| r.0),
        min_radius: f.min_radius.map_or(d.min_radius, |r| r.0),
        curve: f.curve.map_or(d.curve, |a| a.0),
    };
    if filter.min_radius > filter.max_radius {
        let at = cx.key("density_filter", 0).map_or(0, |r| r.start);
        return Err(cx.err(
            cx.key("min_radius", at)
                .or_else(|| cx.key("density_filter", 0)),
            format!(
                "density_filter: min_radius ({}) must not exceed max_radius ({})",
                filter.min_radius, filter.max_radius
            ),
        ));
    }
    Ok(filter)
}

/// A curve's or keyframe's `colour` / `colours` as the two maps' linear colours (`span` is
/// called only for an error: computing spans eagerly made loading quadratic in the curves).
pub(super) fn colours_of(
    cx: &Ctx<'_>,
    span: &dyn Fn() -> Option<Range<usize>>,
    what: &str,
    one: Option<Colour>,
    two: Option<ColourPair>,
) -> Result<Option<[[f64; 3]; 2]>, SceneError> {
    match (one, two) {
        (Some(_), Some(_)) => Err(cx.err(
            span(),
            format!("{what}: give `colour` (both maps) or `colours` (w1 and w2), not both"),
        )),
        (Some(c), None) => Ok(Some([c.0.to_linear(); 2])),
        (None, Some(p)) => Ok(Some(p.0.map(|c| c.to_linear()))),
        (None, None) => Ok(None),
    }
}

/// Checks each job: a segmentation's parameters fit its method and their ranges, a measure
/// job's parameters their ranges; its mesh file exists (relative to the scene file) unless it
/// is the synthetic molar.
fn jobs(
    cx: &Ctx<'_>,
    path: &Path,
    entries: Vec<JobEntry>,
) -> Result<(Vec<Job>, Vec<MeasureJob>), SceneError> {
    let base = path.parent().unwrap_or(Path::new("."));
    let mut checked = Vec::new();
    let mut measures = Vec::new();
    let mesh_of = |e: &JobEntry| match e {
        JobEntry::Segment(j) => j.mesh.clone(),
        JobEntry::Measure(m) => m.mesh.clone(),
    };
    for (i, entry) in entries.iter().enumerate() {
        let mesh = mesh_of(entry);
        let nth_mesh = entries[..i].iter().filter(|e| mesh_of(e) == mesh).count();
        let mesh_span = || {
            cx.value_of("mesh", &mesh, nth_mesh)
                .or_else(|| cx.key("jobs", 0))
        };
        let mesh_path = match entry {
            JobEntry::Segment(job) => {
                let resolved = segment_job(cx, &entries[..i], i, job, base, &mesh_span)?;
                let p = resolved.mesh_path().map(Path::to_path_buf);
                checked.push(resolved);
                p
            }
            JobEntry::Measure(spec) => {
                let resolved = spec.clone().resolve(base).map_err(|e| {
                    // The field nearest to the job's mesh; a parameter named in the command
                    // line's spelling (`min-area`) is no key, and points at the mesh.
                    let span = mesh_span()
                        .zip(e.field())
                        .and_then(|(m, field)| cx.key_near(field, m.start))
                        .or_else(mesh_span);
                    cx.err(span, format!("job {}: {e}", i + 1))
                })?;
                let stem = resolved.mesh_stem();
                if let Some(first) = measures
                    .iter()
                    .position(|m: &MeasureJob| m.mesh_stem() == stem)
                {
                    let first = entries
                        .iter()
                        .enumerate()
                        .filter(|(_, e)| matches!(e, JobEntry::Measure(_)))
                        .nth(first)
                        .map_or(0, |(j, _)| j + 1);
                    return Err(cx.err(
                        mesh_span(),
                        format!(
                            "job {}: job {first} already measures a mesh named {stem}: both \
                             would write {stem}.measure.json; measure a mesh once, or rename \
                             one of the meshes",
                            i + 1
                        ),
                    ));
                }
                let p = resolved.mesh_path().map(Path::to_path_buf);
                measures.push(resolved);
                p
            }
        };
        if let Some(p) = mesh_path {
            let problem = match std::fs::metadata(&p) {
                Ok(m) if m.is_file() => None,
                Ok(m) if m.is_dir() => Some("is a directory, not a mesh file"),
                Ok(_) => Some("is not a regular file (a FIFO, a device or a socket)"),
                Err(_) => Some("not found"),
            };
            if let Some(problem) = problem {
                return Err(cx.err(
                    mesh_span(),
                    format!(
                        "job {}: mesh {} {problem} (paths are relative to the scene file; \
                         `{}` generates a molar)",
                        i + 1,
                        p.display(),
                        SYNTHETIC_MOLAR
                    ),
                ));
            }
        }
    }
    Ok((checked, measures))
}

/// Checks one segmentation job (the `i`-th entry, after `before`).
fn segment_job(
    cx: &Ctx<'_>,
    before: &[JobEntry],
    i: usize,
    job: &JobSpec,
    base: &Path,
    mesh_span: &dyn Fn() -> Option<Range<usize>>,
) -> Result<Job, SceneError> {
    let nth_method = before
        .iter()
        .filter(|e| matches!(e, JobEntry::Segment(j) if j.method == job.method))
        .count();
    let method_span = || {
        cx.value_of("method", job.method.as_str(), nth_method)
            .or_else(mesh_span)
    };
    job.clone().resolve(base).map_err(|e| {
        // A parameter out of range points at the parameter nearest to the job's method.
        let span = match &e {
            SegmentError::OutOfRange { name, .. } => method_span()
                .and_then(|m| cx.key_near(name, m.start))
                .or_else(method_span),
            _ => method_span(),
        };
        cx.err(span, format!("job {}: {e}", i + 1))
    })
}

fn view(cx: &Ctx<'_>, v: &RawView) -> Result<ViewSpec, SceneError> {
    let span = || cx.key("view", 0);
    let window = match (v.centre, v.width) {
        (Some(c), Some(w)) => Some(ViewSpec::Window {
            centre: c.0,
            width: w.0,
        }),
        (None, None) => None,
        _ => return Err(cx.err(span(), "view: give both `centre` and `width`, or neither")),
    };
    let bounds = match (v.min, v.max) {
        (Some(lo), Some(hi)) => {
            if !(lo.0.x < hi.0.x && lo.0.y < hi.0.y) {
                return Err(cx.err(
                    cx.key("max", 0),
                    "view: `max` must be above and right of `min`",
                ));
            }
            Some(ViewSpec::Bounds {
                min: lo.0,
                max: hi.0,
            })
        }
        (None, None) => None,
        _ => return Err(cx.err(span(), "view: give both `min` and `max`, or neither")),
    };
    match (window, bounds) {
        (Some(_), Some(_)) => Err(cx.err(
            span(),
            "view: give `centre`/`width` or `min`/`max`, not both",
        )),
        (Some(_), None) | (None, Some(_)) if v.margin.is_some() => Err(cx.err(
            cx.key("margin", 0),
            "view: `margin` applies only to the automatic view (no centre/width or min/max)",
        )),
        (Some(w), None) => Ok(w),
        (None, Some(b)) => Ok(b),
        (None, None) => Ok(ViewSpec::Auto {
            margin: v.margin.map_or(DEFAULT_MARGIN, |m| m.0),
        }),
    }
}

/// An error about field `field` of job `index` (0-based) of the scene in `text`, pointing at
/// the field when it is written there (else at the job's mesh): for checks that need the job's
/// mesh, which validation does not load.
pub fn job_error(
    path: &Path,
    text: Arc<str>,
    jobs: &[super::JobSpec],
    index: usize,
    field: &str,
    message: impl Into<String>,
) -> SceneError {
    let cx = Ctx {
        path,
        text,
        spans: &super::SpanIndex::default(),
        foreground: [1.0; 3],
    };
    let mesh = &jobs[index].mesh;
    let nth = jobs[..index].iter().filter(|j| j.mesh == *mesh).count();
    let mesh_span = cx.value_of("mesh", mesh, nth);
    let from = mesh_span.as_ref().map_or(0, |r| r.start);
    // The field may come before the mesh in the job: search back to the job's opening bracket.
    let job_start = cx.text[..from].rfind(['(', '{', '[']).unwrap_or(0);
    let span = cx.key(field, job_start).or(mesh_span);
    cx.err(span, format!("job {}: {}", index + 1, message.into()))
}

//! Cross-field validation: what serde cannot check value by value (names, references, keyframe
//! order, which view fields go together), turning a raw scene into a [`Scene`].

use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use glam::DVec3;

use super::raw::{
    Colour, ColourPair, CurvePoint, RawCurve, RawDensityFilter, RawKeyframe, RawScene, RawView,
    ToneKind,
};
use super::{CameraSpec, CanvasSpec, CurveTrack, RenderSpec, Scene, SceneError, ViewSpec, suggest};
use crate::style::{DensityFilter, Layout, Rgb, ToneMap};
use crate::timeline::{CurveState, Ease, Track};

/// Default output size.
pub const DEFAULT_SIZE: (u32, u32) = (800, 600);
/// Default points per frame.
pub const DEFAULT_POINTS: u64 = 1_000_000;
/// Default frames per second.
pub const DEFAULT_FPS: f64 = 24.0;
/// Default split parameter (the paper gives none).
pub const DEFAULT_U: f64 = 0.5;
/// Default blend of a curve's colour maps.
pub const DEFAULT_BLEND: f64 = 0.5;
/// Default margin of the automatic view.
pub const DEFAULT_MARGIN: f64 = 0.05;

struct Ctx<'a> {
    path: &'a Path,
    text: Arc<str>,
    /// The colour of curves that name none (linear light).
    foreground: [f64; 3],
}

impl Ctx<'_> {
    fn err(&self, span: Option<Range<usize>>, msg: impl Into<String>) -> SceneError {
        SceneError::new(self.path, self.text.clone(), span, msg)
    }

    /// The `nth` (0-based) occurrence of `"word"` (or `'word'`) given as the value of `key`
    /// (`key: "word"` in RON, `key = "word"` in TOML).
    fn value_of(&self, key: &str, word: &str, nth: usize) -> Option<Range<usize>> {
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

    /// The first occurrence of a bare key (`key:` in RON, `key =` in TOML) after `from`.
    fn key(&self, key: &str, from: usize) -> Option<Range<usize>> {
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

pub(super) fn validate(raw: RawScene, path: &Path, text: Arc<str>) -> Result<Scene, SceneError> {
    let foreground = raw.canvas.foreground.map_or(Rgb::WHITE, |c| c.0);
    let cx = Ctx {
        path,
        text,
        foreground: foreground.to_linear(),
    };
    let canvas = CanvasSpec {
        width: raw.canvas.size.map_or(DEFAULT_SIZE.0, |s| s.0),
        height: raw.canvas.size.map_or(DEFAULT_SIZE.1, |s| s.1),
        background: raw.canvas.background.map_or(Rgb::BLACK, |c| c.0),
        foreground,
        supersample: raw.canvas.supersample.map_or(2, |s| s.0),
        layout: raw.canvas.layout.map_or(Layout::Cloud, |l| l.0),
        transparent: raw.canvas.transparent.unwrap_or(false),
        depth: raw.canvas.depth.map_or(8, |d| d.0),
    };
    let view = view(&cx, &raw.view)?;
    let r = &raw.render;
    let points = r.points.unwrap_or(DEFAULT_POINTS);
    if points == 0 {
        return Err(cx.err(cx.key("points", 0), "render.points must be at least 1"));
    }
    let tone = match r.tone.map_or(ToneKind::Log, |t| t.0) {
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
    if raw.curves.is_empty() {
        return Err(cx.err(
            cx.key("curves", 0),
            "the scene has no curves: a cloud needs at least one curve",
        ));
    }
    let space = dimensions(&cx, &raw.curves)? == 3;
    let camera = camera(&cx, &raw, space)?;
    let curves = curves(&cx, &raw.curves, space)?;
    let last_key = curves
        .iter()
        .filter_map(|c| c.track.times().last().copied())
        .fold(0.0, f64::max);
    let fps = raw.timeline.fps.map_or(DEFAULT_FPS, |f| f.0);
    let duration = raw.timeline.duration.map_or(last_key, |d| d.0);
    if duration * fps > 1e6 {
        return Err(cx.err(
            cx.key("duration", 0).or_else(|| cx.key("fps", 0)),
            format!("{duration} s at {fps} fps is over a million frames"),
        ));
    }
    jobs(&cx, path, &raw.jobs)?;
    Ok(Scene {
        path: path.to_path_buf(),
        canvas,
        view,
        render,
        fps,
        duration,
        curves,
        jobs: raw.jobs,
        camera,
    })
}

/// Where keyframe `k` of the curve whose name is at `name` gives `field`: the field's first
/// occurrence after the keyframe's `time`.
fn field_span(
    cx: &Ctx<'_>,
    name: &Option<Range<usize>>,
    k: usize,
    field: &str,
) -> Option<Range<usize>> {
    let mut at = name.as_ref()?.start;
    for _ in 0..=k {
        at = cx.key("time", at)?.end;
    }
    cx.key(field, at).or_else(|| name.clone())
}

/// The points of a keyframe with the field that gives each.
fn keyframe_points(k: &RawKeyframe) -> Vec<(&'static str, CurvePoint)> {
    let named = [("p0", k.p0), ("p1", k.p1), ("p2", k.p2), ("p3", k.p3)];
    let mut out: Vec<_> = named
        .iter()
        .filter_map(|(n, p)| p.map(|p| (*n, p)))
        .collect();
    if let Some(c) = &k.control {
        out.extend(c.0.iter().map(|p| ("control", *p)));
    }
    out
}

/// The scene's dimension, 2 or 3, from its points: they must all have the same number of
/// coordinates.
fn dimensions(cx: &Ctx<'_>, raw: &[RawCurve]) -> Result<u8, SceneError> {
    let mut first: Option<(u8, String)> = None;
    for (i, c) in raw.iter().enumerate() {
        let nth = raw[..i].iter().filter(|r| r.name == c.name).count();
        let name = cx.value_of("name", &c.name, nth);
        for (k, key) in c.keyframes.iter().enumerate() {
            for (field, p) in keyframe_points(key) {
                match &first {
                    None => {
                        first = Some((
                            p.dims,
                            format!("curve '{}', keyframe {k}, `{field}`", c.name),
                        ))
                    }
                    Some((dims, at)) if *dims != p.dims => {
                        return Err(cx.err(
                            field_span(cx, &name, k, field),
                            format!(
                                "curve '{}', keyframe {k}: `{field}` has {} coordinates but {at}                                  has {dims}; a scene is 2-D (every point (x, y)) or 3-D (every                                  point (x, y, z)), not both",
                                c.name, p.dims
                            ),
                        ));
                    }
                    Some(_) => {}
                }
            }
        }
    }
    Ok(first.map_or(2, |(d, _)| d))
}

/// The camera of a 3-D scene (default: every field fitted or at its default); an error for a
/// camera in a 2-D scene or a `view` in a 3-D one.
fn camera(cx: &Ctx<'_>, raw: &RawScene, space: bool) -> Result<Option<CameraSpec>, SceneError> {
    let v = &raw.view;
    let has_view = v.centre.is_some() || v.width.is_some() || v.min.is_some() || v.max.is_some();
    if space && has_view {
        return Err(cx.err(
            cx.key("view", 0),
            "a 3-D scene is framed by `camera` (target, azimuth, elevation, distance, fov,              width), not `view`",
        ));
    }
    let Some(c) = &raw.camera else {
        return Ok(space.then(|| CameraSpec {
            fields: [None; 9],
            keyframes: Vec::new(),
            revolution: None,
        }));
    };
    if !space {
        return Err(cx.err(
            cx.key("camera", 0),
            "`camera` needs a 3-D scene: give the curves' points three coordinates (x, y, z)",
        ));
    }
    let fields = |t: Option<super::raw::Point3>,
                  a: Option<super::raw::Finite>,
                  e: Option<super::raw::Elevation>,
                  d: Option<super::raw::Positive>,
                  f: Option<super::raw::FieldOfView>,
                  w: Option<super::raw::Positive>,
                  g: Option<super::raw::Positive>| {
        [
            t.map(|t| t.0.x),
            t.map(|t| t.0.y),
            t.map(|t| t.0.z),
            a.map(|a| a.0),
            e.map(|e| e.0),
            d.map(|d| d.0),
            f.map(|f| f.0),
            w.map(|w| w.0),
            g.map(|g| g.0),
        ]
    };
    let own = fields(
        c.target,
        c.azimuth,
        c.elevation,
        c.distance,
        c.fov,
        c.width,
        c.fog,
    );
    let camera_at = cx.key("camera", 0).map_or(0, |r| r.start);
    let mut keyframes = Vec::with_capacity(c.keyframes.len());
    let mut last = f64::NEG_INFINITY;
    for (k, key) in c.keyframes.iter().enumerate() {
        if key.time.0 <= last {
            return Err(cx.err(
                cx.key("keyframes", camera_at),
                format!(
                    "camera keyframe {k} at t = {} s does not come after the previous one at                      t = {last} s; keyframe times must increase",
                    key.time.0
                ),
            ));
        }
        last = key.time.0;
        let f = fields(
            key.target,
            key.azimuth,
            key.elevation,
            key.distance,
            key.fov,
            key.width,
            key.fog,
        );
        keyframes.push((key.time.0, f, key.ease.map_or(Ease::Linear, |e| e.0)));
    }
    Ok(Some(CameraSpec {
        fields: own,
        keyframes,
        revolution: c.revolution.map(|r| r.0),
    }))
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

/// A curve's or keyframe's `colour` / `colours` as the two maps' linear colours.
fn colours_of(
    cx: &Ctx<'_>,
    span: &Option<Range<usize>>,
    what: &str,
    one: Option<Colour>,
    two: Option<ColourPair>,
) -> Result<Option<[[f64; 3]; 2]>, SceneError> {
    match (one, two) {
        (Some(_), Some(_)) => Err(cx.err(
            span.clone(),
            format!("{what}: give `colour` (both maps) or `colours` (w1 and w2), not both"),
        )),
        (Some(c), None) => Ok(Some([c.0.to_linear(); 2])),
        (None, Some(p)) => Ok(Some(p.0.map(|c| c.to_linear()))),
        (None, None) => Ok(None),
    }
}

/// Checks each segmentation job: its parameters fit its method, its mesh file exists
/// (relative to the scene file) unless it is the synthetic molar.
fn jobs(cx: &Ctx<'_>, path: &Path, jobs: &[super::JobSpec]) -> Result<(), SceneError> {
    let base = path.parent().unwrap_or(Path::new("."));
    for (i, job) in jobs.iter().enumerate() {
        let nth_mesh = jobs[..i].iter().filter(|j| j.mesh == job.mesh).count();
        let mesh_span = || {
            cx.value_of("mesh", &job.mesh, nth_mesh)
                .or_else(|| cx.key("jobs", 0))
        };
        if let Err(e) = job.method() {
            let nth = jobs[..i].iter().filter(|j| j.method == job.method).count();
            let span = cx
                .value_of("method", job.method.as_str(), nth)
                .or_else(mesh_span);
            return Err(cx.err(span, format!("job {}: {e}", i + 1)));
        }
        if let Some(p) = job.mesh_path(base) {
            if !p.is_file() {
                return Err(cx.err(
                    mesh_span(),
                    format!(
                        "job {}: mesh {} not found (paths are relative to the scene file; \
                         `{}` generates a molar)",
                        i + 1,
                        p.display(),
                        super::job::SYNTHETIC_MOLAR
                    ),
                ));
            }
        }
    }
    Ok(())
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

/// A keyframe with every property known or not yet.
#[derive(Clone, Copy)]
struct Partial {
    time: f64,
    points: [Option<DVec3>; 4],
    u: Option<f64>,
    colours: Option<[[f64; 3]; 2]>,
    ease: Ease,
}

fn partial(
    cx: &Ctx<'_>,
    name_span: &Option<Range<usize>>,
    curve: &str,
    i: usize,
    k: &RawKeyframe,
) -> Result<Partial, SceneError> {
    let at = |p: Option<CurvePoint>| p.map(|p| p.at);
    let mut points = [at(k.p0), at(k.p1), at(k.p2), at(k.p3)];
    if let Some(c) = &k.control {
        if points.iter().any(Option::is_some) {
            return Err(cx.err(
                name_span.clone(),
                format!(
                    "curve '{curve}', keyframe {i}: give `control` or `p0`/`p1`/`p2`/`p3`, not \
                     both"
                ),
            ));
        }
        for (slot, p) in points.iter_mut().zip(&c.0) {
            *slot = Some(p.at);
        }
    }
    let what = format!("curve '{curve}', keyframe {i}");
    Ok(Partial {
        time: k.time.0,
        points,
        u: k.u.map(|u| u.0),
        colours: colours_of(cx, name_span, &what, k.colour, k.colours)?,
        ease: k.ease.map_or(Ease::Linear, |e| e.0),
    })
}

/// Whether curve `c` is a cubic (some keyframe gives `p3` or four control points), checked
/// against the scene's dimension and its other keyframes.
fn is_cubic(
    cx: &Ctx<'_>,
    c: &RawCurve,
    name: &Option<Range<usize>>,
    space: bool,
) -> Result<bool, SceneError> {
    let sizes: Vec<(usize, Option<usize>, bool)> = c
        .keyframes
        .iter()
        .enumerate()
        .map(|(k, key)| (k, key.control.as_ref().map(|c| c.0.len()), key.p3.is_some()))
        .collect();
    let cubic_at = sizes.iter().find(|(_, n, p3)| *n == Some(4) || *p3);
    let Some(&(k, n, _)) = cubic_at else {
        return Ok(false);
    };
    let field = if n == Some(4) { "control" } else { "p3" };
    if !space {
        return Err(cx.err(
            field_span(cx, name, k, field),
            format!(
                "curve '{}', keyframe {k}: four control points (a cubic) need a 3-D scene; \
                 give every point three coordinates (x, y, z)",
                c.name
            ),
        ));
    }
    if let Some(&(q, _, _)) = sizes.iter().find(|(_, n, _)| *n == Some(3)) {
        return Err(cx.err(
            field_span(cx, name, q, "control"),
            format!(
                "curve '{}' is a cubic (keyframe {k} gives `{field}`), but keyframe {q} gives \
                 three control points",
                c.name
            ),
        ));
    }
    Ok(true)
}

fn curves(cx: &Ctx<'_>, raw: &[RawCurve], space: bool) -> Result<Vec<CurveTrack>, SceneError> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut name_spans = Vec::with_capacity(raw.len());
    for (i, c) in raw.iter().enumerate() {
        let nth = raw[..i].iter().filter(|r| r.name == c.name).count();
        let span = cx.value_of("name", &c.name, nth);
        if c.name.trim().is_empty() {
            return Err(cx.err(span, format!("curve {i} has an empty name")));
        }
        if let Some(&first) = seen.get(c.name.as_str()) {
            return Err(cx.err(
                span,
                format!(
                    "curve name '{}' is used twice (curves {first} and {i})",
                    c.name
                ),
            ));
        }
        seen.insert(&c.name, i);
        name_spans.push(span);
    }
    let mut cubic = Vec::with_capacity(raw.len());
    for (c, span) in raw.iter().zip(&name_spans) {
        cubic.push(is_cubic(cx, c, span, space)?);
    }
    // A copy has its source's degree unless its own keyframes say cubic.
    for (i, c) in raw.iter().enumerate() {
        let mut src = c.copy.as_deref();
        let mut hops = 0;
        while let (Some(s), false) = (src, cubic[i]) {
            let Some(&j) = seen.get(s) else { break };
            cubic[i] = cubic[j];
            src = raw[j].copy.as_deref();
            hops += 1;
            if hops > raw.len() {
                break;
            }
        }
    }
    for c in raw {
        if let Some(src) = &c.copy {
            if !seen.contains_key(src.as_str()) {
                return Err(cx
                    .err(
                        cx.value_of("copy", src, 0),
                        format!("curve '{}' copies '{src}', which does not exist", c.name),
                    )
                    .with_help(suggest(src, raw.iter().map(|r| r.name.as_str()))));
            }
        }
    }
    let mut resolved: Vec<Option<Track>> = vec![None; raw.len()];
    for i in 0..raw.len() {
        let all = Curves {
            index: &seen,
            spans: &name_spans,
            cubic: &cubic,
        };
        resolve(cx, raw, &all, i, &mut resolved, &mut Vec::new())?;
    }
    Ok(raw
        .iter()
        .zip(resolved)
        .zip(cubic)
        .map(|((c, t), cubic)| CurveTrack {
            name: c.name.clone(),
            weight: c.weight.map_or(1.0, |w| w.0),
            blend: c.blend.map_or(DEFAULT_BLEND, |b| b.0),
            cubic,
            track: t.expect("every curve resolved"),
        })
        .collect())
}

/// Resolves curve `i`'s track, resolving the curve it copies first (with cycle detection).
/// What resolving a curve needs to know about every curve: its index by name, the span of its
/// name and whether it is a cubic.
struct Curves<'a> {
    index: &'a HashMap<&'a str, usize>,
    spans: &'a [Option<Range<usize>>],
    cubic: &'a [bool],
}

fn resolve(
    cx: &Ctx<'_>,
    raw: &[RawCurve],
    all: &Curves<'_>,
    i: usize,
    done: &mut Vec<Option<Track>>,
    stack: &mut Vec<usize>,
) -> Result<(), SceneError> {
    let (index, spans, cubic) = (all.index, all.spans, all.cubic);
    if done[i].is_some() {
        return Ok(());
    }
    let c = &raw[i];
    if stack.contains(&i) {
        let names: Vec<&str> = stack.iter().map(|&j| raw[j].name.as_str()).collect();
        return Err(cx.err(
            spans[i].clone(),
            format!(
                "curves copy each other in a cycle: {} -> {}",
                names.join(" -> "),
                c.name
            ),
        ));
    }
    let what = format!("curve '{}'", c.name);
    let own_colours = colours_of(cx, &spans[i], &what, c.colour, c.colours)?;
    let mut keys: Vec<Partial> = Vec::new();
    if let Some(src) = &c.copy {
        let j = index[src.as_str()];
        stack.push(i);
        resolve(cx, raw, all, j, done, stack)?;
        stack.pop();
        let src_track = done[j].as_ref().expect("resolved above");
        let t0 = src_track.times()[0];
        let s = src_track.states()[0];
        keys.push(Partial {
            time: t0,
            points: s.points.map(Some),
            u: Some(s.u),
            // The curve's own colour wins over the copied one.
            colours: own_colours.or(Some(s.colours)),
            ease: Ease::Linear,
        });
    }
    for (k, key) in c.keyframes.iter().enumerate() {
        let p = partial(cx, &spans[i], &c.name, k, key)?;
        match keys.last_mut() {
            // A keyframe at the copy's start time overrides the copied state there.
            Some(last) if last.time == p.time && k == 0 && c.copy.is_some() => {
                for (a, b) in last.points.iter_mut().zip(p.points) {
                    *a = b.or(*a);
                }
                last.u = p.u.or(last.u);
                last.colours = p.colours.or(last.colours);
            }
            Some(last) if p.time <= last.time => {
                return Err(cx.err(
                    spans[i].clone(),
                    format!(
                        "curve '{}': keyframe {k} at t = {} s does not come after the previous one at t = {} s; keyframe times must increase",
                        c.name, p.time, last.time
                    ),
                ));
            }
            _ => keys.push(p),
        }
    }
    let Some(first) = keys.first() else {
        return Err(cx.err(
            spans[i].clone(),
            format!(
                "curve '{}' has no keyframes (and copies no other curve)",
                c.name
            ),
        ));
    };
    let needed = if cubic[i] { 4 } else { 3 };
    let missing: Vec<&str> = ["p0", "p1", "p2", "p3"][..needed]
        .iter()
        .zip(first.points)
        .filter(|(_, p)| p.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(cx.err(
            spans[i].clone(),
            format!(
                "curve '{}': its first keyframe must give every control point; missing {}",
                c.name,
                missing.join(", ")
            ),
        ));
    }
    // Properties a keyframe leaves out hold their previous value; a curve with no colour has
    // the foreground's.
    let mut state = CurveState {
        points: first.points.map(|p| p.unwrap_or_default()),
        u: first.u.unwrap_or(DEFAULT_U),
        colours: first.colours.or(own_colours).unwrap_or([cx.foreground; 2]),
    };
    let mut track = Vec::with_capacity(keys.len());
    for k in keys {
        for (s, p) in state.points.iter_mut().zip(k.points) {
            if let Some(p) = p {
                *s = p;
            }
        }
        if let Some(u) = k.u {
            state.u = u;
        }
        if let Some(c) = k.colours {
            state.colours = c;
        }
        track.push((k.time, state, k.ease));
    }
    done[i] = Some(Track::new(track));
    Ok(())
}

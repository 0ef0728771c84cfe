//! What makes a scene 3-D: its points' dimension (all the same) and its camera (only in a 3-D
//! scene, which has no `view`).

use std::ops::Range;

use super::raw::{
    CurvePoint, Elevation, FieldOfView, Finite, Point3, Positive, RawCurve, RawKeyframe, RawScene,
    WorldLength,
};
use super::validate::Ctx;
use super::{CameraFields, CameraKeyframe, CameraSpec, SceneError};

/// Where keyframe `k` of the curve whose name is at `name()` gives `field`: the field's first
/// occurrence after the keyframe's `time` (called only for an error).
pub(super) fn field_span(
    cx: &Ctx<'_>,
    name: &dyn Fn() -> Option<Range<usize>>,
    k: usize,
    field: &str,
) -> Option<Range<usize>> {
    let name = name();
    let mut at = name.as_ref()?.start;
    for _ in 0..=k {
        at = cx.key("time", at)?.end;
    }
    cx.key(field, at).or(name)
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
        let name = || cx.spans.curve_name(i);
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
                                "curve '{}', keyframe {k}: `{field}` has {} coordinates but {at} \
                                 has {dims}; a scene is 2-D (every point (x, y)) or 3-D (every \
                                 point (x, y, z)), not both",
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

/// A camera state's fields as written.
fn fields(
    t: Option<Point3>,
    a: Option<Finite>,
    e: Option<Elevation>,
    d: Option<WorldLength>,
    f: Option<FieldOfView>,
    w: Option<WorldLength>,
    g: Option<Positive>,
) -> CameraFields {
    CameraFields {
        target: t.map(|t| t.0),
        azimuth: a.map(|a| a.0),
        elevation: e.map(|e| e.0),
        distance: d.map(|d| d.0),
        fov: f.map(|f| f.0),
        width: w.map(|w| w.0),
        fog: g.map(|g| g.0),
    }
}

/// Whether the scene is 3-D, with its camera (see [`camera`]).
pub(super) fn space_and_camera(
    cx: &Ctx<'_>,
    raw: &RawScene,
) -> Result<(bool, Option<CameraSpec>), SceneError> {
    let space = dimensions(cx, &raw.curves)? == 3;
    Ok((space, camera(cx, raw, space)?))
}

/// The camera of a 3-D scene (default: every field fitted or at its default); an error for a
/// camera in a 2-D scene or a `view` in a 3-D one.
fn camera(cx: &Ctx<'_>, raw: &RawScene, space: bool) -> Result<Option<CameraSpec>, SceneError> {
    let v = &raw.view;
    // `margin` too: the camera's fit has no margin of its own to set.
    let has_view = v.centre.is_some()
        || v.width.is_some()
        || v.min.is_some()
        || v.max.is_some()
        || v.margin.is_some();
    if space && has_view {
        return Err(cx.err(
            cx.key("view", 0),
            "a 3-D scene is framed by `camera` (target, azimuth, elevation, distance, fov, \
             width), not `view`",
        ));
    }
    let Some(c) = &raw.camera else {
        return Ok(space.then(|| CameraSpec {
            fields: CameraFields::default(),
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
    let own = fields(
        c.target,
        c.azimuth,
        c.elevation,
        c.distance,
        c.fov,
        c.width,
        c.fog,
    );
    // Where the camera is written: `camera: (...)` in RON, a `[camera]` table in TOML.
    let camera_at = cx
        .key("camera", 0)
        .map(|r| r.start)
        .or_else(|| cx.table("camera"))
        .unwrap_or(0);
    // `width` frames an orthographic camera only: with a perspective one (fov > 0, the
    // default 35 included) it would be ignored, so it is refused where it is written.
    let width_ignored = |fov: Option<f64>, at: Option<Range<usize>>, what: &str| {
        let fov = fov.map_or_else(|| "the default 35".to_string(), |f| f.to_string());
        cx.err(
            at,
            format!(
                "{what}: `width` frames an orthographic camera (fov: 0), but this camera is \
                 perspective (fov {fov}); give fov: 0 or leave width out"
            ),
        )
    };
    let mut fov = own.fov;
    if own.width.is_some() && fov != Some(0.0) {
        return Err(width_ignored(fov, cx.key("width", camera_at), "camera"));
    }
    let mut keyframes = Vec::with_capacity(c.keyframes.len());
    let mut last = f64::NEG_INFINITY;
    for (k, key) in c.keyframes.iter().enumerate() {
        if key.time.0 <= last {
            return Err(cx.err(
                cx.nth_key("time", camera_at, k)
                    .or_else(|| cx.key("keyframes", camera_at)),
                format!(
                    "camera keyframe {k} at t = {} s does not come after the previous one at \
                     t = {last} s; keyframe times must increase",
                    key.time.0
                ),
            ));
        }
        last = key.time.0;
        fov = key.fov.map(|f| f.0).or(fov);
        if key.width.is_some() && fov != Some(0.0) {
            let time = cx.nth_key("time", camera_at, k);
            let at = time
                .as_ref()
                .and_then(|t| cx.key("width", t.start))
                .or(time);
            return Err(width_ignored(fov, at, &format!("camera keyframe {k}")));
        }
        let f = fields(
            key.target,
            key.azimuth,
            key.elevation,
            key.distance,
            key.fov,
            key.width,
            key.fog,
        );
        keyframes.push(CameraKeyframe {
            time: key.time.0,
            fields: f,
            ease: key.ease.unwrap_or_default(),
        });
    }
    Ok(Some(CameraSpec {
        fields: own,
        keyframes,
        revolution: c.revolution.map(|r| r.0),
    }))
}

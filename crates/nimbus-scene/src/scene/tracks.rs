//! Curve tracks from a scene's curves: unique names, copies resolved (cycles refused),
//! keyframe times increasing, omitted properties held from the previous keyframe.

use std::collections::HashMap;
use std::ops::Range;

use glam::DVec3;

use super::raw::{CurvePoint, RawCurve, RawKeyframe};
use super::space::field_span;
use super::validate::{Ctx, DEFAULT_BLEND, DEFAULT_U, colours_of};
use super::{CurveTrack, SceneError};
use nimbus_base::names::suggest;
use nimbus_geom::timeline::{CurveState, Ease, Track};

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
    name_span: &dyn Fn() -> Option<Range<usize>>,
    curve: &str,
    i: usize,
    k: &RawKeyframe,
) -> Result<Partial, SceneError> {
    let at = |p: Option<CurvePoint>| p.map(|p| p.at);
    let mut points = [at(k.p0), at(k.p1), at(k.p2), at(k.p3)];
    if let Some(c) = &k.control {
        if points.iter().any(Option::is_some) {
            return Err(cx.err(
                name_span(),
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
        ease: k.ease.unwrap_or_default(),
    })
}

/// Whether curve `c` is a cubic by its own keyframes (some keyframe gives `p3` or four control
/// points), checked against the scene's dimension and its other keyframes.
fn is_cubic(
    cx: &Ctx<'_>,
    c: &RawCurve,
    name: &dyn Fn() -> Option<Range<usize>>,
    space: bool,
) -> Result<bool, SceneError> {
    let Some((k, field)) = first_cubic_key(c) else {
        return Ok(false);
    };
    let sizes = |k: &RawKeyframe| k.control.as_ref().map(|c| c.0.len());
    let cubic_at = c.keyframes.iter().map(sizes).enumerate();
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
    if let Some((q, _)) = cubic_at.clone().find(|(_, n)| *n == Some(3)) {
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

/// The first keyframe of `c` that makes it a cubic, and the field that does (`p3` or four
/// `control` points).
fn first_cubic_key(c: &RawCurve) -> Option<(usize, &'static str)> {
    c.keyframes.iter().enumerate().find_map(|(k, key)| {
        if key.control.as_ref().is_some_and(|c| c.0.len() == 4) {
            Some((k, "control"))
        } else {
            key.p3.is_some().then_some((k, "p3"))
        }
    })
}

/// Curve names to indices: names must be non-empty and unique, and every copy must name a
/// curve.
fn names<'a>(
    cx: &Ctx<'_>,
    raw: &'a [RawCurve],
    name_span: &dyn Fn(usize) -> Option<Range<usize>>,
) -> Result<HashMap<&'a str, usize>, SceneError> {
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(raw.len());
    for (i, c) in raw.iter().enumerate() {
        if c.name.trim().is_empty() {
            return Err(cx.err(name_span(i), format!("curve {i} has an empty name")));
        }
        if let Some(&first) = seen.get(c.name.as_str()) {
            return Err(cx.err(
                name_span(i),
                format!(
                    "curve name '{}' is used twice (curves {first} and {i})",
                    c.name
                ),
            ));
        }
        seen.insert(&c.name, i);
    }
    for (i, c) in raw.iter().enumerate() {
        if let Some(src) = &c.copy {
            if !seen.contains_key(src.as_str()) {
                return Err(cx
                    .err(
                        cx.spans.curve_copy(i),
                        format!("curve '{}' copies '{src}', which does not exist", c.name),
                    )
                    .with_help(suggest(src, raw.iter().map(|r| r.name.as_str()))));
            }
        }
    }
    Ok(seen)
}

/// The scene's curve tracks (`space`: a 3-D scene, where a curve may be a cubic).
pub(super) fn curves(
    cx: &Ctx<'_>,
    raw: &[RawCurve],
    space: bool,
) -> Result<Vec<CurveTrack>, SceneError> {
    // Where curve i's name is written, from the span index (a name's text may hold quotes or
    // escapes, which a search for it would miss).
    let name_span = |i: usize| cx.spans.curve_name(i);
    let seen = names(cx, raw, &name_span)?;
    // A copy has its source's degree unless its own keyframes say cubic.
    let mut cubic = Vec::with_capacity(raw.len());
    for (i, c) in raw.iter().enumerate() {
        cubic.push(is_cubic(cx, c, &|| name_span(i), space)?);
    }
    // Copy chains are followed with a loop, not recursion: a chain may be as long as the file.
    let mut resolved: Vec<Option<Track>> = vec![None; raw.len()];
    let mut on_chain = vec![false; raw.len()];
    for start in 0..raw.len() {
        let mut chain: Vec<usize> = Vec::new();
        let mut i = start;
        while resolved[i].is_none() {
            if on_chain[i] {
                let from = chain.iter().position(|&j| j == i).unwrap_or(0);
                let names: Vec<&str> = chain[from..]
                    .iter()
                    .map(|&j| raw[j].name.as_str())
                    .collect();
                return Err(cx.err(
                    name_span(i),
                    format!(
                        "curves copy each other in a cycle: {} -> {}",
                        names.join(" -> "),
                        raw[i].name
                    ),
                ));
            }
            on_chain[i] = true;
            chain.push(i);
            match &raw[i].copy {
                Some(src) => i = seen[src.as_str()],
                None => break,
            }
        }
        for &i in chain.iter().rev() {
            let src = raw[i].copy.as_ref().map(|src| seen[src.as_str()]);
            // A copy has its source's degree: `p3` cannot turn a quadratic's copy into a cubic.
            if let (Some(j), Some((k, field))) = (src, first_cubic_key(&raw[i])) {
                if !cubic[j] {
                    return Err(cx.err(
                        field_span(cx, &|| name_span(i), k, field),
                        format!(
                            "curve '{}', keyframe {k}: `{field}` makes a cubic, but the curve \
                             copies '{}', a quadratic, and a copy has its source's degree; drop \
                             `{field}` or make '{}' a cubic",
                            raw[i].name, raw[j].name, raw[j].name
                        ),
                    ));
                }
            }
            cubic[i] |= src.is_some_and(|j| cubic[j]);
            let copied = src.and_then(|j| resolved[j].as_ref());
            let span = || name_span(i);
            resolved[i] = Some(resolve(cx, &raw[i], copied, cubic[i], &span)?);
            on_chain[i] = false;
        }
    }
    let mut tracks = Vec::with_capacity(raw.len());
    for (i, ((c, t), cubic)) in raw.iter().zip(resolved).zip(cubic).enumerate() {
        let track = t.expect("every curve resolved");
        let scatter = super::scatter::scatter(cx, i, c, &track, &|| name_span(i))?;
        tracks.push(CurveTrack {
            name: c.name.clone(),
            weight: c.weight.map_or(1.0, |w| w.0),
            blend: c.blend.map_or(DEFAULT_BLEND, |b| b.0),
            cubic,
            track,
            scatter,
        });
    }
    Ok(tracks)
}

/// The least time between two keyframes of a curve: a spline's tangents divide by it.
const MIN_KEY_GAP: f64 = 1e-6;

/// Whether keyframes at `a` < `b` are closer than [`MIN_KEY_GAP`], allowing for the rounding of
/// typed decimals: `1.000001` and `1` are 9.99999999917733e-7 apart as floats, and keyframes
/// typed exactly 1e-6 s apart must pass.
fn too_close(a: f64, b: f64) -> bool {
    let rounding = 8.0 * f64::EPSILON * (a.abs() + b.abs() + MIN_KEY_GAP);
    b - a < MIN_KEY_GAP - rounding
}

/// Curve `c`'s track, given the track of the curve it copies (already resolved) and whether it
/// is a cubic.
fn resolve(
    cx: &Ctx<'_>,
    c: &RawCurve,
    copied: Option<&Track>,
    cubic: bool,
    span: &dyn Fn() -> Option<Range<usize>>,
) -> Result<Track, SceneError> {
    let what = format!("curve '{}'", c.name);
    let own_colours = colours_of(cx, span, &what, c.colour, c.colours)?;
    let mut keys: Vec<Partial> = Vec::new();
    if let Some(src_track) = copied {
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
    // Where keyframe k's time is written: its curve's k-th `time` after the curve's name (no
    // other field of a curve is called `time`), else the name.
    let key_time = |k: usize| {
        let name = span();
        let from = name.as_ref().map_or(0, |r| r.start);
        cx.nth_key("time", from, k).or(name)
    };
    for (k, key) in c.keyframes.iter().enumerate() {
        let p = partial(cx, span, &c.name, k, key)?;
        match keys.last_mut() {
            // A keyframe at the copy's start time overrides the copied state there.
            Some(last) if last.time == p.time && k == 0 && c.copy.is_some() => {
                for (a, b) in last.points.iter_mut().zip(p.points) {
                    *a = b.or(*a);
                }
                last.u = p.u.or(last.u);
                last.colours = p.colours.or(last.colours);
            }
            Some(last) if p.time > last.time && too_close(last.time, p.time) => {
                return Err(cx.err(
                    key_time(k),
                    format!(
                        "curve '{}': keyframe {k} at t = {:e} s is only {:e} s after the previous one; keyframes must be at least {MIN_KEY_GAP:e} s apart",
                        c.name,
                        p.time,
                        p.time - last.time
                    ),
                ));
            }
            Some(last) if p.time <= last.time => {
                return Err(cx.err(
                    key_time(k),
                    format!(
                        "curve '{}': keyframe {k} at t = {} s does not come after the previous one at t = {} s; keyframe times must increase",
                        c.name, p.time, last.time
                    ),
                ));
            }
            _ => keys.push(p),
        }
    }
    if let Some(first) = keys.first_mut() {
        first.colours = first.colours.or(own_colours);
    }
    fill_track(cx, span, &c.name, keys, cubic)
}

/// The track of resolved keyframes `keys`: the first must give every control point (four for
/// a cubic); a property
/// a later keyframe leaves out holds its previous value.
fn fill_track(
    cx: &Ctx<'_>,
    span: &dyn Fn() -> Option<Range<usize>>,
    name: &str,
    keys: Vec<Partial>,
    cubic: bool,
) -> Result<Track, SceneError> {
    let Some(first) = keys.first() else {
        return Err(cx.err(
            span(),
            format!("curve '{name}' has no keyframes (and copies no other curve)"),
        ));
    };
    let needed = if cubic { 4 } else { 3 };
    let missing: Vec<&str> = ["p0", "p1", "p2", "p3"][..needed]
        .iter()
        .zip(first.points)
        .filter(|(_, p)| p.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(cx.err(
            span(),
            format!(
                "curve '{name}': its first keyframe must give every control point; missing {}",
                missing.join(", ")
            ),
        ));
    }
    // A curve with no colour has the foreground's.
    let mut state = CurveState {
        points: first.points.map(|p| p.unwrap_or_default()),
        u: first.u.unwrap_or(DEFAULT_U),
        colours: first.colours.unwrap_or([cx.foreground; 2]),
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
    Ok(Track::new(track))
}

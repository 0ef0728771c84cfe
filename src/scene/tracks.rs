//! Curve tracks from a scene's curves: unique names, copies resolved (cycles refused),
//! keyframe times increasing, omitted properties held from the previous keyframe.

use std::collections::HashMap;
use std::ops::Range;

use glam::DVec2;

use super::raw::{RawCurve, RawKeyframe};
use super::validate::{Ctx, DEFAULT_U};
use super::{CurveTrack, SceneError};
use crate::names::suggest;
use crate::timeline::{CurveState, Ease, Track};

/// A keyframe with every property known or not yet.
#[derive(Clone, Copy)]
struct Partial {
    time: f64,
    points: [Option<DVec2>; 3],
    u: Option<f64>,
    ease: Ease,
}

fn partial(
    cx: &Ctx<'_>,
    name_span: &Option<Range<usize>>,
    curve: &str,
    i: usize,
    k: &RawKeyframe,
) -> Result<Partial, SceneError> {
    let mut points = [k.p0.map(|p| p.0), k.p1.map(|p| p.0), k.p2.map(|p| p.0)];
    if let Some(c) = k.control {
        if points.iter().any(Option::is_some) {
            return Err(cx.err(
                name_span.clone(),
                format!(
                    "curve '{curve}', keyframe {i}: give `control` or `p0`/`p1`/`p2`, not both"
                ),
            ));
        }
        points = c.0.map(Some);
    }
    Ok(Partial {
        time: k.time.0,
        points,
        u: k.u.map(|u| u.0),
        ease: k.ease.unwrap_or_default(),
    })
}

pub(super) fn curves(cx: &Ctx<'_>, raw: &[RawCurve]) -> Result<Vec<CurveTrack>, SceneError> {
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
        resolve(
            cx,
            raw,
            &seen,
            &name_spans,
            i,
            &mut resolved,
            &mut Vec::new(),
        )?;
    }
    Ok(raw
        .iter()
        .zip(resolved)
        .map(|(c, t)| CurveTrack {
            name: c.name.clone(),
            weight: c.weight.map_or(1.0, |w| w.0),
            track: t.expect("every curve resolved"),
        })
        .collect())
}

/// Resolves curve `i`'s track, resolving the curve it copies first (with cycle detection).
fn resolve(
    cx: &Ctx<'_>,
    raw: &[RawCurve],
    index: &HashMap<&str, usize>,
    spans: &[Option<Range<usize>>],
    i: usize,
    done: &mut Vec<Option<Track>>,
    stack: &mut Vec<usize>,
) -> Result<(), SceneError> {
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
    let mut keys: Vec<Partial> = Vec::new();
    if let Some(src) = &c.copy {
        let j = index[src.as_str()];
        stack.push(i);
        resolve(cx, raw, index, spans, j, done, stack)?;
        stack.pop();
        let src_track = done[j].as_ref().expect("resolved above");
        let t0 = src_track.times()[0];
        let s = src_track.states()[0];
        keys.push(Partial {
            time: t0,
            points: s.points.map(Some),
            u: Some(s.u),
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
    done[i] = Some(fill_track(cx, &spans[i], &c.name, keys)?);
    Ok(())
}

/// The track of resolved keyframes `keys`: the first must give every control point; a property
/// a later keyframe leaves out holds its previous value.
fn fill_track(
    cx: &Ctx<'_>,
    span: &Option<Range<usize>>,
    name: &str,
    keys: Vec<Partial>,
) -> Result<Track, SceneError> {
    let Some(first) = keys.first() else {
        return Err(cx.err(
            span.clone(),
            format!("curve '{name}' has no keyframes (and copies no other curve)"),
        ));
    };
    let missing: Vec<&str> = ["p0", "p1", "p2"]
        .iter()
        .zip(first.points)
        .filter(|(_, p)| p.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(cx.err(
            span.clone(),
            format!(
                "curve '{name}': its first keyframe must give every control point; missing {}",
                missing.join(", ")
            ),
        ));
    }
    let mut state = CurveState {
        points: first.points.map(|p| p.unwrap_or_default()),
        u: first.u.unwrap_or(DEFAULT_U),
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
        track.push((k.time, state, k.ease));
    }
    Ok(Track::new(track))
}

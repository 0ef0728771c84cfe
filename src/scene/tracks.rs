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
    name_span: &dyn Fn() -> Option<Range<usize>>,
    curve: &str,
    i: usize,
    k: &RawKeyframe,
) -> Result<Partial, SceneError> {
    let mut points = [k.p0.map(|p| p.0), k.p1.map(|p| p.0), k.p2.map(|p| p.0)];
    if let Some(c) = k.control {
        if points.iter().any(Option::is_some) {
            return Err(cx.err(
                name_span(),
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
    // Where curve i's name is written: searched only for an error, so that loading stays
    // linear in the number of curves.
    let name_span = |i: usize| {
        let nth = raw[..i].iter().filter(|r| r.name == raw[i].name).count();
        cx.value_of("name", &raw[i].name, nth)
    };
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
            let copied = raw[i]
                .copy
                .as_ref()
                .and_then(|src| resolved[seen[src.as_str()]].as_ref());
            resolved[i] = Some(resolve(cx, &raw[i], copied, &|| name_span(i))?);
            on_chain[i] = false;
        }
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

/// The least time between two keyframes of a curve: a spline's tangents divide by it.
const MIN_KEY_GAP: f64 = 1e-6;

/// Curve `c`'s track, given the track of the curve it copies (already resolved).
fn resolve(
    cx: &Ctx<'_>,
    c: &RawCurve,
    copied: Option<&Track>,
    span: &dyn Fn() -> Option<Range<usize>>,
) -> Result<Track, SceneError> {
    let mut keys: Vec<Partial> = Vec::new();
    if let Some(src_track) = copied {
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
        let p = partial(cx, span, &c.name, k, key)?;
        match keys.last_mut() {
            // A keyframe at the copy's start time overrides the copied state there.
            Some(last) if last.time == p.time && k == 0 && c.copy.is_some() => {
                for (a, b) in last.points.iter_mut().zip(p.points) {
                    *a = b.or(*a);
                }
                last.u = p.u.or(last.u);
            }
            Some(last) if p.time > last.time && p.time - last.time < MIN_KEY_GAP => {
                return Err(cx.err(
                    span(),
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
                    span(),
                    format!(
                        "curve '{}': keyframe {k} at t = {} s does not come after the previous one at t = {} s; keyframe times must increase",
                        c.name, p.time, last.time
                    ),
                ));
            }
            _ => keys.push(p),
        }
    }
    fill_track(cx, span, &c.name, keys)
}

/// The track of resolved keyframes `keys`: the first must give every control point; a property
/// a later keyframe leaves out holds its previous value.
fn fill_track(
    cx: &Ctx<'_>,
    span: &dyn Fn() -> Option<Range<usize>>,
    name: &str,
    keys: Vec<Partial>,
) -> Result<Track, SceneError> {
    let Some(first) = keys.first() else {
        return Err(cx.err(
            span(),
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
            span(),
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

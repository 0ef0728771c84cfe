//! `scatter` on a curve: turbulence as seeded, jittered copies of the curve beside it. Each copy
//! displaces every control point by a fixed random vector in the unit ball times the curve's
//! jitter at that time, so a copy moves smoothly with its curve between frames (no flicker),
//! and the jitter itself can be keyframed.

use std::ops::Range;

use glam::DVec3;

use super::SceneError;
use super::raw::RawCurve;
use super::validate::Ctx;
use nimbus_base::rng::{WyRand, mix};
use nimbus_geom::timeline::{Track, ValueTrack};

/// Default jitter, as a fraction of the diameter of the curve's control points at its first
/// keyframe.
const DEFAULT_JITTER: f64 = 0.05;

/// A curve's scattered copies.
#[derive(Debug, Clone, PartialEq)]
pub struct Scatter {
    /// Per copy, the direction (in the unit ball) in which each control point is displaced.
    offsets: Vec<[DVec3; 4]>,
    /// The jitter (world units) over time.
    jitter: ValueTrack,
}

impl Scatter {
    /// Scattered copies with these per-copy displacement directions (each in the unit ball) and
    /// this jitter over time.
    pub fn new(offsets: Vec<[DVec3; 4]>, jitter: ValueTrack) -> Scatter {
        Scatter { offsets, jitter }
    }

    /// How many copies.
    pub fn copies(&self) -> usize {
        self.offsets.len()
    }

    /// The jitter at time `t`, world units (a spline's overshoot below 0 is clamped).
    pub fn jitter_at(&self, t: f64) -> f64 {
        self.jitter.sample(t)[0].max(0.0)
    }

    /// Copy `k`'s control points, for the curve's control points `points` at time `t`.
    pub fn copy_points(&self, k: usize, points: [DVec3; 4], t: f64) -> [DVec3; 4] {
        let j = self.jitter_at(t);
        std::array::from_fn(|i| points[i] + j * self.offsets[k][i])
    }
}

/// A point uniformly in the unit ball, by rejection from the cube (deterministic: the same
/// stream gives the same points on every machine).
fn in_ball(rng: &mut WyRand) -> DVec3 {
    loop {
        let mut c = || 2.0 * f64::from(rng.next_f32()) - 1.0;
        let p = DVec3::new(c(), c(), c());
        if p.length_squared() <= 1.0 {
            return p;
        }
    }
}

/// Curve `index`'s scatter, checked: its keyframes may set `jitter` only when it has one.
pub(super) fn scatter(
    cx: &Ctx<'_>,
    index: usize,
    raw: &RawCurve,
    track: &Track,
    span: &dyn Fn() -> Option<Range<usize>>,
) -> Result<Option<Scatter>, SceneError> {
    let Some(s) = raw.scatter else {
        if let Some(k) = raw.keyframes.iter().position(|k| k.jitter.is_some()) {
            return Err(cx.err(
                span(),
                format!(
                    "curve '{}', keyframe {k}: `jitter` needs `scatter: (copies: N)` on the curve",
                    raw.name
                ),
            ));
        }
        return Ok(None);
    };
    let first = track.states()[0].points;
    let (lo, hi) = first
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    let own = s
        .jitter
        .map_or(DEFAULT_JITTER * (hi - lo).length(), |j| j.0);
    let jitter = ValueTrack::held(
        own,
        raw.keyframes
            .iter()
            .map(|k| (k.time.0, k.jitter.map(|j| j.0), k.ease.unwrap_or_default())),
    );
    let seed = mix(s.seed.unwrap_or(0) ^ mix(index as u64 + 1));
    let offsets = (0..s.copies.0)
        .map(|c| {
            let mut rng = WyRand::new(mix(seed ^ u64::from(c)));
            std::array::from_fn(|_| in_ball(&mut rng))
        })
        .collect();
    Ok(Some(Scatter::new(offsets, jitter)))
}

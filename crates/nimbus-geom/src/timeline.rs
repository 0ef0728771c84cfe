//! Keyframe tracks sampled at a time t: the interpolation modes of scene files.
//!
//! A keyframe's mode governs the motion from the previous keyframe into it:
//!
//! - `step`: hold the previous value, jump at the keyframe's time;
//! - `linear`: constant speed;
//! - `ease-in-out`: cosine easing, at rest at both keyframes;
//! - `smooth`: a cubic Hermite segment whose tangent at each keyframe is the central difference
//!   of its neighbours (one-sided at the first and last keyframe), so a run of `smooth`
//!   segments is C1 through its keyframes (Catmull-Rom on non-uniform times).
//!
//! Every transcendental comes from `libm`, so sampled states are the same on every platform.

use glam::DVec3;

nimbus_base::names::named_enum!(
    /// Interpolation mode of a keyframe.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum Ease("interpolation") {
        /// Hold, then jump.
        Step = "step",
        /// Constant speed.
        #[default]
        Linear = "linear",
        /// Cosine ease in and out.
        EaseInOut = "ease-in-out",
        /// C1 spline.
        Smooth = "smooth",
    }
);

/// The animated properties of one curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveState {
    /// Control points P0..P3 in space. A 2-D scene has z = 0; a quadratic leaves P3 unused
    /// (zero): the interpolation is per coordinate, so neither changes the other values.
    pub points: [DVec3; 4],
    /// Split parameter.
    pub u: f64,
    /// The colours of the curve's two maps, in linear-light RGB: interpolated in linear light
    /// with the keyframe's ease (and clamped into [0, 1] where a spline overshoots).
    pub colours: [[f64; 3]; 2],
}

/// Smallest and largest u a spline may produce; beyond them it is clamped (with a warning).
pub const U_RANGE: (f64, f64) = (1e-3, 1.0 - 1e-3);

/// A curve's keyframes, fully resolved: every keyframe carries the whole state.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    times: Vec<f64>,
    states: Vec<CurveState>,
    eases: Vec<Ease>,
}

/// One sample of a track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The state at the sampled time.
    pub state: CurveState,
    /// Whether u had to be clamped into [`U_RANGE`].
    pub u_clamped: bool,
}

impl Track {
    /// A track from keyframes `(time, state, ease)` with strictly increasing times.
    ///
    /// # Panics
    /// When `keys` is empty or times do not increase; the scene validator guarantees both.
    pub fn new(keys: Vec<(f64, CurveState, Ease)>) -> Track {
        assert!(!keys.is_empty(), "a track needs a keyframe");
        assert!(
            keys.windows(2).all(|w| w[0].0 < w[1].0),
            "keyframe times must increase"
        );
        let mut t = Track {
            times: Vec::with_capacity(keys.len()),
            states: Vec::with_capacity(keys.len()),
            eases: Vec::with_capacity(keys.len()),
        };
        for (time, state, ease) in keys {
            t.times.push(time);
            t.states.push(state);
            t.eases.push(ease);
        }
        t
    }

    /// Keyframe times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Keyframe states.
    pub fn states(&self) -> &[CurveState] {
        &self.states
    }

    /// The state at time `t` (held before the first and after the last keyframe).
    pub fn sample(&self, t: f64) -> Sample {
        let n = self.times.len();
        let k = self.times.partition_point(|&x| x <= t);
        if k == 0 {
            return plain(self.states[0]);
        }
        if k == n {
            return plain(self.states[n - 1]);
        }
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let s = (t - t0) / (t1 - t0);
        let (a, b) = (&self.states[k - 1], &self.states[k]);
        match self.eases[k] {
            Ease::Step => plain(*a),
            Ease::Linear => plain(lerp_state(a, b, s)),
            Ease::EaseInOut => plain(lerp_state(
                a,
                b,
                0.5 - 0.5 * libm::cos(std::f64::consts::PI * s),
            )),
            Ease::Smooth => {
                let (ma, mb) = (self.tangent(k - 1), self.tangent(k));
                let dt = t1 - t0;
                let h = hermite(s);
                let mut points = [DVec3::ZERO; 4];
                for (i, p) in points.iter_mut().enumerate() {
                    *p = h[0] * a.points[i]
                        + h[1] * dt * ma.points[i]
                        + h[2] * b.points[i]
                        + h[3] * dt * mb.points[i];
                }
                let u = h[0] * a.u + h[1] * dt * ma.u + h[2] * b.u + h[3] * dt * mb.u;
                let clamped_u = u.clamp(U_RANGE.0, U_RANGE.1);
                let colours = std::array::from_fn(|k| {
                    std::array::from_fn(|c| {
                        let v = h[0] * a.colours[k][c]
                            + h[1] * dt * ma.colours[k][c]
                            + h[2] * b.colours[k][c]
                            + h[3] * dt * mb.colours[k][c];
                        v.clamp(0.0, 1.0)
                    })
                });
                Sample {
                    state: CurveState {
                        points,
                        u: clamped_u,
                        colours,
                    },
                    u_clamped: clamped_u != u,
                }
            }
        }
    }

    /// The derivative estimate at keyframe `k` (per second), as a state-shaped value.
    fn tangent(&self, k: usize) -> CurveState {
        let n = self.times.len();
        let (i, j) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let dt = self.times[j] - self.times[i];
        let (a, b) = (&self.states[i], &self.states[j]);
        CurveState {
            points: std::array::from_fn(|p| (b.points[p] - a.points[p]) / dt),
            u: (b.u - a.u) / dt,
            colours: std::array::from_fn(|k| {
                std::array::from_fn(|c| (b.colours[k][c] - a.colours[k][c]) / dt)
            }),
        }
    }
}

fn plain(state: CurveState) -> Sample {
    Sample {
        state,
        u_clamped: false,
    }
}

fn lerp_state(a: &CurveState, b: &CurveState, s: f64) -> CurveState {
    CurveState {
        points: std::array::from_fn(|i| a.points[i].lerp(b.points[i], s)),
        u: a.u + (b.u - a.u) * s,
        colours: std::array::from_fn(|k| {
            std::array::from_fn(|c| a.colours[k][c] + (b.colours[k][c] - a.colours[k][c]) * s)
        }),
    }
}

/// Keyframed numbers (a camera's target, angles, distance, ...), with the same eases as a
/// [`Track`]: `smooth` is the same Catmull-Rom spline on non-uniform times.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueTrack {
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    eases: Vec<Ease>,
}

impl ValueTrack {
    /// A track from keyframes `(time, values, ease)`, times strictly increasing, every keyframe
    /// with the same number of values.
    ///
    /// # Panics
    /// When `keys` is empty, times do not increase or the lengths differ (the validator
    /// guarantees all three).
    pub fn new(keys: Vec<(f64, Vec<f64>, Ease)>) -> ValueTrack {
        assert!(!keys.is_empty(), "a track needs a keyframe");
        assert!(
            keys.windows(2)
                .all(|w| w[0].0 < w[1].0 && w[0].1.len() == w[1].1.len())
        );
        let (mut times, mut values, mut eases) = (Vec::new(), Vec::new(), Vec::new());
        for (t, v, e) in keys {
            times.push(t);
            values.push(v);
            eases.push(e);
        }
        ValueTrack {
            times,
            values,
            eases,
        }
    }

    /// One number held from keyframe to keyframe: `start` at t = 0 unless a keyframe is there,
    /// then at each keyframe `(time, value, ease)` its value, or the one before where it gives
    /// none. Times must increase (as [`ValueTrack::new`]).
    pub fn held(
        start: f64,
        keys: impl IntoIterator<Item = (f64, Option<f64>, Ease)>,
    ) -> ValueTrack {
        let mut out = Vec::new();
        let mut value = start;
        for (time, v, ease) in keys {
            if out.is_empty() && time > 0.0 {
                out.push((0.0, vec![start], Ease::Linear));
            }
            value = v.unwrap_or(value);
            out.push((time, vec![value], ease));
        }
        if out.is_empty() {
            out.push((0.0, vec![start], Ease::Linear));
        }
        ValueTrack::new(out)
    }

    /// The keyframes' values, in time order.
    pub fn values(&self) -> &[Vec<f64>] {
        &self.values
    }

    /// The values at time `t` (held before the first and after the last keyframe).
    pub fn sample(&self, t: f64) -> Vec<f64> {
        let n = self.times.len();
        let k = self.times.partition_point(|&x| x <= t);
        if k == 0 || k == n {
            return self.values[k.saturating_sub(1).min(n - 1)].clone();
        }
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let s = (t - t0) / (t1 - t0);
        let (a, b) = (&self.values[k - 1], &self.values[k]);
        let mix = |s: f64| a.iter().zip(b).map(|(x, y)| x + (y - x) * s).collect();
        match self.eases[k] {
            Ease::Step => a.clone(),
            Ease::Linear => mix(s),
            Ease::EaseInOut => mix(0.5 - 0.5 * libm::cos(std::f64::consts::PI * s)),
            Ease::Smooth => {
                let (ma, mb) = (self.tangent(k - 1), self.tangent(k));
                let (dt, h) = (t1 - t0, hermite(s));
                (0..a.len())
                    .map(|i| h[0] * a[i] + h[1] * dt * ma[i] + h[2] * b[i] + h[3] * dt * mb[i])
                    .collect()
            }
        }
    }

    fn tangent(&self, k: usize) -> Vec<f64> {
        let n = self.times.len();
        let (i, j) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let dt = self.times[j] - self.times[i];
        self.values[i]
            .iter()
            .zip(&self.values[j])
            .map(|(a, b)| (b - a) / dt)
            .collect()
    }
}

/// Cubic Hermite basis h00, h10, h01, h11 at s.
fn hermite(s: f64) -> [f64; 4] {
    let (s2, s3) = (s * s, s * s * s);
    [
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: f64, u: f64) -> CurveState {
        CurveState {
            points: [
                DVec3::new(x, 0.0, 0.0),
                DVec3::new(x, 1.0, 0.0),
                DVec3::new(x, 2.0, 0.0),
                DVec3::ZERO,
            ],
            u,
            colours: [[1.0; 3]; 2],
        }
    }

    fn track(ease: Ease) -> Track {
        Track::new(vec![
            (0.0, state(0.0, 0.5), Ease::Linear),
            (1.0, state(2.0, 0.5), ease),
            (3.0, state(-1.0, 0.5), ease),
            (4.0, state(5.0, 0.5), ease),
        ])
    }

    #[test]
    fn every_mode_hits_its_keyframes_exactly() {
        for ease in [Ease::Step, Ease::Linear, Ease::EaseInOut, Ease::Smooth] {
            let tr = track(ease);
            for (t, s) in tr.times().iter().zip(tr.states()) {
                assert_eq!(tr.sample(*t).state, *s, "{ease:?} at {t}");
            }
            assert_eq!(tr.sample(-1.0).state, tr.states()[0]);
            assert_eq!(tr.sample(9.0).state, tr.states()[3]);
        }
    }

    #[test]
    fn step_holds_then_jumps_and_linear_is_midway() {
        let x = |tr: &Track, t| tr.sample(t).state.points[0].x;
        assert_eq!(x(&track(Ease::Step), 2.9), 2.0);
        assert_eq!(x(&track(Ease::Linear), 2.0), 0.5);
        // Ease-in-out is at rest at the keyframes: a tiny step moves it far less than linear.
        let e = x(&track(Ease::EaseInOut), 1.01) - 2.0;
        let l = x(&track(Ease::Linear), 1.01) - 2.0;
        assert!(e.abs() < 0.05 * l.abs());
    }

    #[test]
    fn smooth_is_c1_across_keyframes_and_linear_is_not() {
        let slope = |tr: &Track, a: f64, b: f64| {
            (tr.sample(b).state.points[0].x - tr.sample(a).state.points[0].x) / (b - a)
        };
        let h = 1e-5;
        for knot in [1.0, 3.0] {
            let tr = track(Ease::Smooth);
            let left = slope(&tr, knot - h, knot);
            let right = slope(&tr, knot, knot + h);
            assert!(
                (left - right).abs() < 1e-3,
                "kink of {} at {knot}",
                left - right
            );
            let lin = track(Ease::Linear);
            assert!((slope(&lin, knot - h, knot) - slope(&lin, knot, knot + h)).abs() > 0.5);
        }
    }

    #[test]
    fn value_tracks_ease_like_curve_tracks() {
        for ease in [Ease::Step, Ease::Linear, Ease::EaseInOut, Ease::Smooth] {
            let keys = [(0.0, 0.0), (1.0, 2.0), (3.0, -1.0), (4.0, 5.0)];
            let values = ValueTrack::new(
                keys.iter()
                    .map(|&(t, x)| (t, vec![x, 2.0 * x], ease))
                    .collect(),
            );
            let curve = track(ease);
            for i in 0..=40 {
                let t = f64::from(i) / 10.0;
                let v = values.sample(t);
                assert!(
                    (v[0] - curve.sample(t).state.points[0].x).abs() < 1e-12,
                    "{ease:?} {t}"
                );
                assert!((v[1] - 2.0 * v[0]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn smooth_u_is_clamped_into_range() {
        let tr = Track::new(vec![
            (0.0, state(0.0, 0.5), Ease::Linear),
            (1.0, state(0.0, 0.999), Ease::Smooth),
            (2.0, state(0.0, 0.01), Ease::Smooth),
            (3.0, state(0.0, 0.999), Ease::Smooth),
        ]);
        let any_clamped = (0..300).any(|i| {
            let s = tr.sample(i as f64 / 100.0);
            assert!(s.state.u >= U_RANGE.0 && s.state.u <= U_RANGE.1);
            s.u_clamped
        });
        assert!(any_clamped);
    }
}

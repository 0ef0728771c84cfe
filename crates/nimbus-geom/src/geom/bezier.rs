//! Quadratic Bézier curves: evaluation by de Casteljau and subdivision at a parameter.

use glam::DVec2;

/// A quadratic Bézier curve given by its control polygon P0, P1, P2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadBezier {
    /// Start point, B(0).
    pub p0: DVec2,
    /// Middle control point (not on the curve in general).
    pub p1: DVec2,
    /// End point, B(1).
    pub p2: DVec2,
}

/// The intermediate points of de Casteljau's algorithm at one parameter (the paper's eqs. 2-5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeCasteljau {
    /// P01(t) = (1-t) P0 + t P1.
    pub p01: DVec2,
    /// P11(t) = (1-t) P1 + t P2.
    pub p11: DVec2,
    /// P02(t) = (1-t) P01(t) + t P11(t), the point of the curve.
    pub p02: DVec2,
}

impl QuadBezier {
    /// A curve from its three control points.
    pub const fn new(p0: DVec2, p1: DVec2, p2: DVec2) -> Self {
        Self { p0, p1, p2 }
    }

    /// The control points as an array.
    pub fn points(&self) -> [DVec2; 3] {
        [self.p0, self.p1, self.p2]
    }

    /// The intermediate points of de Casteljau's algorithm at `t`.
    pub fn de_casteljau(&self, t: f64) -> DeCasteljau {
        let p01 = self.p0.lerp(self.p1, t);
        let p11 = self.p1.lerp(self.p2, t);
        DeCasteljau {
            p01,
            p11,
            p02: p01.lerp(p11, t),
        }
    }

    /// The point B(t) of the curve, by de Casteljau's algorithm.
    pub fn eval(&self, t: f64) -> DVec2 {
        self.de_casteljau(t).p02
    }

    /// Splits the curve at `u` into the sub-curves for t in [0, u] and [u, 1]; their control
    /// polygons are (P0, P01(u), P02(u)) and (P02(u), P11(u), P2).
    pub fn split(&self, u: f64) -> (QuadBezier, QuadBezier) {
        let d = self.de_casteljau(u);
        (
            QuadBezier::new(self.p0, d.p01, d.p02),
            QuadBezier::new(d.p02, d.p11, self.p2),
        )
    }

    /// The diameter of the control polygon: its longest side.
    pub fn diameter(&self) -> f64 {
        let [a, b, c] = self.points();
        a.distance(b).max(b.distance(c)).max(a.distance(c))
    }

    /// Whether all coordinates are finite.
    pub fn is_finite(&self) -> bool {
        self.p0.is_finite() && self.p1.is_finite() && self.p2.is_finite()
    }

    /// The distance from `q` to the curve, by sampling and a few Newton-free refinements of the
    /// parameter (ternary search around the best sample). Accurate to about 1e-9 of the
    /// diameter; used by tests and by the curve panel.
    pub fn distance_to(&self, q: DVec2) -> f64 {
        nearest_distance(|t| self.eval(t).distance_squared(q), 256)
    }
}

/// The square root of the smallest value of `dist2(t)` over t in [0, 1]: the best of
/// `samples + 1` evenly spaced samples, refined by a ternary search over the neighbouring
/// sample intervals. For the squared distance from a point to a curve, that is the distance to
/// the curve (to about 1e-9 of its size for the curves the tests use).
pub(crate) fn nearest_distance(dist2: impl Fn(f64) -> f64, samples: usize) -> f64 {
    let (mut best_t, mut best) = (0.0, f64::INFINITY);
    for i in 0..=samples {
        let t = i as f64 / samples as f64;
        let d = dist2(t);
        if d < best {
            (best, best_t) = (d, t);
        }
    }
    let step = 1.0 / samples as f64;
    let (mut lo, mut hi) = ((best_t - step).max(0.0), (best_t + step).min(1.0));
    for _ in 0..60 {
        let m1 = lo + (hi - lo) / 3.0;
        let m2 = hi - (hi - lo) / 3.0;
        if dist2(m1) < dist2(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    dist2(0.5 * (lo + hi)).sqrt().min(best.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> QuadBezier {
        QuadBezier::new(
            DVec2::new(-1.0, 0.5),
            DVec2::new(2.0, 3.0),
            DVec2::new(4.0, -1.0),
        )
    }

    #[test]
    fn de_casteljau_matches_bernstein_form() {
        let c = curve();
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            let bern = (1.0 - t) * (1.0 - t) * c.p0 + 2.0 * t * (1.0 - t) * c.p1 + t * t * c.p2;
            assert!(c.eval(t).distance(bern) < 1e-12);
        }
        assert_eq!(c.eval(0.0), c.p0);
        assert_eq!(c.eval(1.0), c.p2);
    }

    #[test]
    fn split_halves_trace_the_curve() {
        let c = curve();
        let u = 0.3;
        let (s1, s2) = c.split(u);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            assert!(s1.eval(t).distance(c.eval(u * t)) < 1e-12);
            assert!(s2.eval(t).distance(c.eval(u + (1.0 - u) * t)) < 1e-12);
        }
    }

    #[test]
    fn distance_to_curve_points_is_zero_and_off_curve_positive() {
        let c = curve();
        assert!(c.distance_to(c.eval(0.37)) < 1e-9);
        let q = c.eval(0.5) + DVec2::new(0.0, 0.25);
        assert!(c.distance_to(q) > 0.1);
    }
}

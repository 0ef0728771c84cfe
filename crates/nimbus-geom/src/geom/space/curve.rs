//! Bézier curves in space (quadratic or cubic, points in R³): evaluation and subdivision by de
//! Casteljau, degree elevation, the distance from a point.

use glam::DVec3;

/// A quadratic (three control points) or cubic (four) Bézier curve in R³.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpaceCurve {
    /// P0, P1, P2.
    Quadratic([DVec3; 3]),
    /// P0, P1, P2, P3.
    Cubic([DVec3; 4]),
}

impl SpaceCurve {
    /// The control points.
    pub fn points(&self) -> &[DVec3] {
        match self {
            SpaceCurve::Quadratic(p) => p,
            SpaceCurve::Cubic(p) => p,
        }
    }

    /// The first control point, B(0).
    pub fn start(&self) -> DVec3 {
        self.points()[0]
    }

    /// The last control point, B(1).
    pub fn end(&self) -> DVec3 {
        *self.points().last().unwrap_or(&DVec3::ZERO)
    }

    /// The point B(t).
    pub fn eval(&self, t: f64) -> DVec3 {
        let mut work = [DVec3::ZERO; 4];
        let pts = self.points();
        let n = pts.len();
        work[..n].copy_from_slice(pts);
        for level in 1..n {
            for i in 0..n - level {
                work[i] = work[i].lerp(work[i + 1], t);
            }
        }
        work[0]
    }

    /// The control polygons of the parts for t in [0, u] and [u, 1] (same degree as the curve).
    pub fn split(&self, u: f64) -> (Vec<DVec3>, Vec<DVec3>) {
        let pts = self.points();
        let n = pts.len();
        let mut work = pts.to_vec();
        let mut left = vec![work[0]];
        let mut right = vec![work[n - 1]];
        for level in 1..n {
            for i in 0..n - level {
                work[i] = work[i].lerp(work[i + 1], u);
            }
            left.push(work[0]);
            right.push(work[n - 1 - level]);
        }
        right.reverse();
        (left, right)
    }

    /// The quadratic written as a cubic: (P0, (P0 + 2 P1) / 3, (2 P1 + P2) / 3, P2). A cubic is
    /// returned unchanged.
    pub fn elevated(&self) -> [DVec3; 4] {
        match *self {
            SpaceCurve::Quadratic([a, b, c]) => [a, (a + 2.0 * b) / 3.0, (2.0 * b + c) / 3.0, c],
            SpaceCurve::Cubic(p) => p,
        }
    }

    /// The longest distance between two control points.
    pub fn diameter(&self) -> f64 {
        let pts = self.points();
        let mut d: f64 = 0.0;
        for (i, a) in pts.iter().enumerate() {
            for b in &pts[i + 1..] {
                d = d.max(a.distance(*b));
            }
        }
        d
    }

    /// Whether every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.points().iter().all(|p| p.is_finite())
    }

    /// The distance from `q` to the curve: dense sampling, then a ternary search around the best
    /// sample (accurate to about 1e-9 of the diameter for the curves tests use).
    pub fn distance_to(&self, q: DVec3) -> f64 {
        crate::geom::bezier::nearest_distance(|t| self.eval(t).distance_squared(q), 512)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic() -> SpaceCurve {
        SpaceCurve::Cubic([
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, 0.5),
            DVec3::new(3.0, -1.0, 2.0),
            DVec3::new(4.0, 1.0, -1.0),
        ])
    }

    #[test]
    fn de_casteljau_matches_bernstein_form() {
        let c = cubic();
        let p = c.points();
        for i in 0..=20 {
            let t = i as f64 / 20.0;
            let s = 1.0 - t;
            let bern = s * s * s * p[0]
                + 3.0 * s * s * t * p[1]
                + 3.0 * s * t * t * p[2]
                + t * t * t * p[3];
            assert!(c.eval(t).distance(bern) < 1e-12);
        }
    }

    #[test]
    fn split_halves_trace_the_curve() {
        let c = cubic();
        let u = 0.35;
        let (l, r) = c.split(u);
        let (l, r) = (
            SpaceCurve::Cubic([l[0], l[1], l[2], l[3]]),
            SpaceCurve::Cubic([r[0], r[1], r[2], r[3]]),
        );
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            assert!(l.eval(t).distance(c.eval(u * t)) < 1e-12);
            assert!(r.eval(t).distance(c.eval(u + (1.0 - u) * t)) < 1e-12);
        }
    }

    #[test]
    fn elevation_keeps_the_curve() {
        let q = SpaceCurve::Quadratic([
            DVec3::ZERO,
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(4.0, 0.0, 1.0),
        ]);
        let c = SpaceCurve::Cubic(q.elevated());
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            assert!(q.eval(t).distance(c.eval(t)) < 1e-12);
        }
        assert!(c.distance_to(q.eval(0.3)) < 1e-9);
        assert!(c.distance_to(q.eval(0.3) + DVec3::new(0.0, 0.0, 5.0)) > 1.0);
    }
}

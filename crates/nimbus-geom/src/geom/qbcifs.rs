//! The QBCIFS construction: the two affine maps whose attractor is a given quadratic Bézier curve.
//!
//! For a curve with control polygon (P0, P1, P2) and a split parameter 0 < u < 1, w1 sends the
//! polygon onto (P0, P01(u), P02(u)) and w2 onto (P02(u), P11(u), P2) (section II-B of the paper).
//! With a = P1 - P0 and b = P2 - P0, the linear part of w1 sends a to u a and b to
//! 2u(1-u) a + u² b: its eigenvalues are u and u², but it is not a normal matrix, so its norm can
//! exceed 1. w2 is the same construction about P2 with 1 - u in place of u.
//!
//! # Collinear control polygons
//!
//! Write P1 = P0 + λ(P2 - P0) when the three points are collinear. No affine map of the plane sends
//! the (flat) polygon onto the sub-polygons unless λ = 1/2 or all three points coincide, so
//! nimbus uses, by [`MapKind`]:
//!
//! - λ = 1/2 ([`MapKind::MidpointCollinear`]): the limit of the exact maps as P1 leaves the line
//!   *perpendicularly*: w1 scales by u along the line and by u² across it, about P0; w2 by 1 - u
//!   and (1 - u)², about P2. The exact maps scale by u² along the direction in which P1 leaves the
//!   line, so a departure at an oblique angle has a different limit: the maps jump there. That is
//!   the mathematics of the construction, not a numerical artefact.
//! - 0 <= λ <= 1, λ != 1/2 ([`MapKind::CollinearSegment`]): the curve is the segment P0P2,
//!   traversed monotonically; the maps split that segment at B(u) with along-line ratio
//!   s = 2λu(1-u) + u² (and s² across), so the attractor is still the curve.
//! - λ outside [0, 1], or P0 = P2 with P1 elsewhere ([`MapKind::LeastSquares`]): the least-squares
//!   (minimum-norm) affine fit of the three point pairs. Its attractor is not the curve; callers
//!   warn.
//! - all three points equal ([`MapKind::Point`]): contractions by u and 1 - u onto the point.
//!
//! Curves that are only *nearly* collinear keep their exact maps, whose shear grows like
//! 1 / offset: that is the true mathematics, and the pooled convergence check
//! ([`super::Ifs::check_convergence`]) is what guards against its consequences.

use glam::{DAffine2, DMat2, DVec2};

use super::spaces::{Plane, SplitMaps, check_split};
use super::{GeomError, QuadBezier};

/// Relative tolerance under which P1 counts as on the line P0P2 (distance over diameter), and
/// under which P0 and P2 count as coincident.
const COLLINEAR_EPS: f64 = 1e-12;

/// How the maps of a curve were obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapKind {
    /// The exact triangle-to-triangle maps of the QBCIFS theorem.
    Exact,
    /// Collinear with P1 at the midpoint: the perpendicular limit of the exact maps.
    MidpointCollinear,
    /// Collinear with P1 inside the segment but not at its midpoint (λ given).
    CollinearSegment {
        /// P1 = P0 + λ (P2 - P0).
        lambda: f64,
    },
    /// All three control points coincide.
    Point,
    /// No affine map fits exactly; least-squares fit (the attractor is not the curve).
    LeastSquares {
        /// P1 = P0 + λ (P2 - P0), or NaN when P0 = P2.
        lambda: f64,
    },
}

/// The two maps of the QBCIFS theorem for one curve: w1 fixes P0, w2 fixes P2.
pub type CurveMaps = SplitMaps<Plane>;

/// Builds the QBCIFS maps of `curve` split at `u`.
///
/// # Errors
/// [`GeomError::InvalidSplit`] when u is not in the open interval (0, 1);
/// [`GeomError::NonFinite`] when a control point is NaN or infinite.
pub fn qbcifs_maps(curve: &QuadBezier, u: f64) -> Result<CurveMaps, GeomError> {
    check_split(u, curve.is_finite(), || {
        format!("control points {:?}", curve.points())
    })?;
    let QuadBezier { p0, p1, p2 } = *curve;
    let diameter = curve.diameter();
    if diameter == 0.0 {
        return Ok(CurveMaps {
            w1: scale_about(p0, DVec2::X, u, u),
            w2: scale_about(p2, DVec2::X, 1.0 - u, 1.0 - u),
            kind: MapKind::Point,
        });
    }
    let chord = p2 - p0;
    let chord_len = chord.length();
    if chord_len <= COLLINEAR_EPS * diameter {
        return Ok(least_squares(curve, u, f64::NAN));
    }
    let a = p1 - p0;
    let offset = chord.perp_dot(a) / chord_len;
    if offset.abs() > COLLINEAR_EPS * diameter {
        return Ok(exact(curve, u));
    }
    let lambda = a.dot(chord) / (chord_len * chord_len);
    let e = chord / chord_len;
    if (lambda - 0.5).abs() <= COLLINEAR_EPS {
        Ok(CurveMaps {
            w1: scale_about(p0, e, u, u * u),
            w2: scale_about(p2, e, 1.0 - u, (1.0 - u) * (1.0 - u)),
            kind: MapKind::MidpointCollinear,
        })
    } else if (0.0..=1.0).contains(&lambda) {
        // B(t) = P0 + (2λt(1-t) + t²)(P2 - P0): the along-line ratio at the split.
        let s = 2.0 * lambda * u * (1.0 - u) + u * u;
        Ok(CurveMaps {
            w1: scale_about(p0, e, s, s * s),
            w2: scale_about(p2, e, 1.0 - s, (1.0 - s) * (1.0 - s)),
            kind: MapKind::CollinearSegment { lambda },
        })
    } else {
        Ok(least_squares(curve, u, lambda))
    }
}

/// The exact maps: solve A [a b] = [a' b'] for each map in the frame of its fixed point.
fn exact(curve: &QuadBezier, u: f64) -> CurveMaps {
    let QuadBezier { p0, p1, p2 } = *curve;
    let v = 1.0 - u;
    let a = p1 - p0;
    let b = p2 - p0;
    let m1 =
        DMat2::from_cols(u * a, 2.0 * u * v * a + u * u * b) * DMat2::from_cols(a, b).inverse();
    let c = p1 - p2;
    let d = p0 - p2;
    let m2 =
        DMat2::from_cols(v * c, 2.0 * u * v * c + v * v * d) * DMat2::from_cols(c, d).inverse();
    CurveMaps {
        w1: about(p0, m1),
        w2: about(p2, m2),
        kind: MapKind::Exact,
    }
}

/// The affine map with linear part `m` that fixes `centre`.
fn about(centre: DVec2, m: DMat2) -> DAffine2 {
    DAffine2::from_mat2_translation(m, centre - m * centre)
}

/// Scales by `along` in direction `e` (unit) and by `across` perpendicular to it, about `centre`.
fn scale_about(centre: DVec2, e: DVec2, along: f64, across: f64) -> DAffine2 {
    let n = e.perp();
    let m = along * outer(e, e) + across * outer(n, n);
    about(centre, m)
}

/// The outer product x yᵀ.
fn outer(x: DVec2, y: DVec2) -> DMat2 {
    DMat2::from_cols(x * y.x, x * y.y)
}

/// Minimum-norm least-squares affine maps sending the control polygon onto the sub-polygons.
fn least_squares(curve: &QuadBezier, u: f64, lambda: f64) -> CurveMaps {
    let (s1, s2) = curve.split(u);
    CurveMaps {
        w1: fit_affine(&curve.points(), &s1.points()),
        w2: fit_affine(&curve.points(), &s2.points()),
        kind: MapKind::LeastSquares { lambda },
    }
}

/// The affine map minimising the squared error from `from` to `to`, with the smallest linear part
/// when the fit is not unique (the points are collinear).
fn fit_affine(from: &[DVec2; 3], to: &[DVec2; 3]) -> DAffine2 {
    let mean_from = (from[0] + from[1] + from[2]) / 3.0;
    let mean_to = (to[0] + to[1] + to[2]) / 3.0;
    let mut xx = DMat2::ZERO;
    let mut yx = DMat2::ZERO;
    for (p, q) in from.iter().zip(to) {
        let x = *p - mean_from;
        let y = *q - mean_to;
        xx += outer(x, x);
        yx += outer(y, x);
    }
    let m = yx * symmetric_pinv(xx);
    DAffine2::from_mat2_translation(m, mean_to - m * mean_from)
}

/// Pseudo-inverse of a symmetric positive semi-definite 2x2 matrix.
fn symmetric_pinv(m: DMat2) -> DMat2 {
    let (a, b, d) = (m.x_axis.x, m.y_axis.x, m.y_axis.y);
    let mean = 0.5 * (a + d);
    let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (l1, l2) = (mean + radius, mean - radius);
    let tol = 1e-12 * l1.abs().max(f64::MIN_POSITIVE);
    // Eigenvector of l1.
    let v1 = if b.abs() > tol {
        DVec2::new(l1 - d, b).normalize()
    } else if a >= d {
        DVec2::X
    } else {
        DVec2::Y
    };
    let v2 = v1.perp();
    let mut inv = DMat2::ZERO;
    if l1 > tol {
        inv += outer(v1, v1) * (1.0 / l1);
    }
    if l2 > tol {
        inv += outer(v2, v2) * (1.0 / l2);
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for test inputs (splitmix64).
    struct Gen(u64);
    impl Gen {
        fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn point(&mut self) -> DVec2 {
            DVec2::new(self.next_f64() * 20.0 - 10.0, self.next_f64() * 20.0 - 10.0)
        }
        fn curve(&mut self) -> QuadBezier {
            QuadBezier::new(self.point(), self.point(), self.point())
        }
    }

    fn p(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn mat_dist(a: &DAffine2, b: &DAffine2) -> f64 {
        let d = a.matrix2 - b.matrix2;
        let t = a.translation - b.translation;
        d.x_axis.length().max(d.y_axis.length()).max(t.length())
    }

    #[test]
    fn theorem_holds_for_random_curves() {
        let mut g = Gen(7);
        for _ in 0..500 {
            let c = g.curve();
            let u = 0.02 + 0.96 * g.next_f64();
            let maps = qbcifs_maps(&c, u).unwrap();
            assert_eq!(maps.kind, MapKind::Exact);
            let tol = 1e-9 * c.diameter();
            for i in 0..=16 {
                let t = i as f64 / 16.0;
                let b = c.eval(t);
                assert!(maps.w1.transform_point2(b).distance(c.eval(u * t)) < tol);
                assert!(
                    maps.w2
                        .transform_point2(b)
                        .distance(c.eval(u + (1.0 - u) * t))
                        < tol,
                    "w2 fails for {c:?} u={u} t={t}"
                );
            }
            // P0 and P2 are the fixed points.
            assert!(maps.w1.transform_point2(c.p0).distance(c.p0) < tol);
            assert!(maps.w2.transform_point2(c.p2).distance(c.p2) < tol);
        }
    }

    #[test]
    fn maps_send_polygon_onto_subpolygons() {
        let c = QuadBezier::new(p(0.0, 0.0), p(1.0, 2.0), p(3.0, 0.5));
        let u = 0.4;
        let maps = qbcifs_maps(&c, u).unwrap();
        let (s1, s2) = c.split(u);
        for (x, y) in c.points().iter().zip(s1.points()) {
            assert!(maps.w1.transform_point2(*x).distance(y) < 1e-12);
        }
        for (x, y) in c.points().iter().zip(s2.points()) {
            assert!(maps.w2.transform_point2(*x).distance(y) < 1e-12);
        }
    }

    #[test]
    fn linear_parts_have_eigenvalues_u_and_u_squared() {
        let c = QuadBezier::new(p(-2.0, 1.0), p(0.5, 4.0), p(3.0, -1.0));
        let u: f64 = 0.3;
        let maps = qbcifs_maps(&c, u).unwrap();
        for (m, s) in [(maps.w1.matrix2, u), (maps.w2.matrix2, 1.0 - u)] {
            assert!((m.determinant() - s * s * s).abs() < 1e-12);
            let trace = m.x_axis.x + m.y_axis.y;
            assert!((trace - (s + s * s)).abs() < 1e-12);
        }
    }

    #[test]
    fn barycentric_combinations_are_preserved() {
        let mut g = Gen(11);
        for _ in 0..100 {
            let c = g.curve();
            let maps = qbcifs_maps(&c, 0.5).unwrap();
            let (a, b) = (g.next_f64(), g.next_f64());
            let (a0, a1) = (a * (1.0 - b), a * b);
            let a2 = 1.0 - a0 - a1;
            let x = a0 * c.p0 + a1 * c.p1 + a2 * c.p2;
            for w in [maps.w1, maps.w2] {
                let lhs = w.transform_point2(x);
                let rhs = a0 * w.transform_point2(c.p0)
                    + a1 * w.transform_point2(c.p1)
                    + a2 * w.transform_point2(c.p2);
                assert!(lhs.distance(rhs) < 1e-9 * c.diameter());
            }
        }
    }

    #[test]
    fn chaos_game_on_one_curve_stays_on_it() {
        let mut g = Gen(3);
        let c = QuadBezier::new(p(-10.0, 0.0), p(0.0, 1.0), p(10.0, 0.0));
        let maps = qbcifs_maps(&c, 0.37).unwrap();
        let mut x = p(5.0, 5.0);
        // One pixel of a 1024-pixel-wide view of the curve.
        let pixel = c.diameter() / 1024.0;
        for i in 0..20_000 {
            x = if g.next_f64() < 0.5 { maps.w1 } else { maps.w2 }.transform_point2(x);
            if i >= 50 {
                assert!(c.distance_to(x) < pixel, "point {x} off the curve");
            }
        }
    }

    #[test]
    fn midpoint_collinear_uses_perpendicular_limit() {
        let c = QuadBezier::new(p(-10.0, 0.0), p(0.0, -1.5), p(10.0, -3.0));
        let u = 0.5;
        let maps = qbcifs_maps(&c, u).unwrap();
        assert_eq!(maps.kind, MapKind::MidpointCollinear);
        let e = (c.p2 - c.p0).normalize();
        let n = e.perp();
        assert!((maps.w1.matrix2 * e - u * e).length() < 1e-12);
        assert!((maps.w1.matrix2 * n - u * u * n).length() < 1e-12);
        assert!((maps.w2.matrix2 * n - 0.25 * n).length() < 1e-12);
        // The attractor is still the curve (a segment traversed at uniform speed here).
        for i in 0..=8 {
            let t = i as f64 / 8.0;
            let b = c.eval(t);
            assert!(maps.w1.transform_point2(b).distance(c.eval(u * t)) < 1e-12);
            assert!(
                maps.w2
                    .transform_point2(b)
                    .distance(c.eval(u + (1.0 - u) * t))
                    < 1e-12
            );
        }
    }

    #[test]
    fn maps_move_continuously_across_the_line_at_the_midpoint() {
        let (a, b) = (p(-10.0, 0.0), p(10.0, -3.0));
        let mid = 0.5 * (a + b);
        let n = (b - a).normalize().perp();
        let u = 0.3;
        let limit = qbcifs_maps(&QuadBezier::new(a, mid, b), u).unwrap();
        for h in [1e-2, 1e-4, 1e-6, -1e-6, -1e-4, -1e-2] {
            let m = qbcifs_maps(&QuadBezier::new(a, mid + h * n, b), u).unwrap();
            assert_eq!(m.kind, MapKind::Exact);
            let d = mat_dist(&m.w1, &limit.w1).max(mat_dist(&m.w2, &limit.w2));
            assert!(d < 10.0 * h.abs(), "jump of {d} at offset {h}");
        }
    }

    #[test]
    fn oblique_departure_has_a_different_limit() {
        let (a, b) = (p(-10.0, 0.0), p(10.0, 0.0));
        let mid = 0.5 * (a + b);
        let limit = qbcifs_maps(&QuadBezier::new(a, mid, b), 0.5).unwrap();
        let oblique = DVec2::new(1.0, 1.0).normalize();
        let m = qbcifs_maps(&QuadBezier::new(a, mid + 1e-7 * oblique, b), 0.5).unwrap();
        assert!(mat_dist(&m.w1, &limit.w1) > 0.05);
    }

    #[test]
    fn collinear_inside_segment_keeps_the_segment_as_attractor() {
        let c = QuadBezier::new(p(0.0, 0.0), p(1.0, 0.0), p(4.0, 0.0));
        let u = 0.5;
        let maps = qbcifs_maps(&c, u).unwrap();
        assert!(
            matches!(maps.kind, MapKind::CollinearSegment { lambda } if (lambda - 0.25).abs() < 1e-12)
        );
        // The speed along the segment is not uniform, so the maps preserve the set, not the
        // parametrisation: w1 sends the segment onto [P0, B(u)] and w2 onto [B(u), P2].
        let split = c.eval(u);
        assert!(maps.w1.transform_point2(c.p0).distance(c.p0) < 1e-12);
        assert!(maps.w1.transform_point2(c.p2).distance(split) < 1e-12);
        assert!(maps.w2.transform_point2(c.p0).distance(split) < 1e-12);
        assert!(maps.w2.transform_point2(c.p2).distance(c.p2) < 1e-12);
        for i in 0..=8 {
            let q = c.eval(i as f64 / 8.0);
            for w in [maps.w1, maps.w2] {
                let img = w.transform_point2(q);
                assert!(img.y.abs() < 1e-12 && (-1e-12..=4.0 + 1e-12).contains(&img.x));
            }
        }
    }

    #[test]
    fn collinear_outside_or_closed_falls_back_to_least_squares() {
        let outside = QuadBezier::new(p(0.0, 0.0), p(6.0, 0.0), p(4.0, 0.0));
        let m = qbcifs_maps(&outside, 0.5).unwrap();
        assert!(matches!(m.kind, MapKind::LeastSquares { lambda } if (lambda - 1.5).abs() < 1e-12));
        assert!(m.w1.matrix2.is_finite() && m.w2.matrix2.is_finite());
        let closed = QuadBezier::new(p(1.0, 1.0), p(2.0, 3.0), p(1.0, 1.0));
        let m = qbcifs_maps(&closed, 0.5).unwrap();
        assert!(matches!(m.kind, MapKind::LeastSquares { lambda } if lambda.is_nan()));
        assert!(m.w1.matrix2.is_finite() && m.w1.translation.is_finite());
    }

    #[test]
    fn point_curve_contracts_to_the_point() {
        let c = QuadBezier::new(p(2.0, 3.0), p(2.0, 3.0), p(2.0, 3.0));
        let m = qbcifs_maps(&c, 0.5).unwrap();
        assert_eq!(m.kind, MapKind::Point);
        assert!(m.w1.transform_point2(p(4.0, 3.0)).distance(p(3.0, 3.0)) < 1e-12);
    }

    #[test]
    fn bad_split_and_non_finite_points_are_errors() {
        let c = QuadBezier::new(p(0.0, 0.0), p(1.0, 1.0), p(2.0, 0.0));
        for u in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
            assert!(matches!(
                qbcifs_maps(&c, u),
                Err(GeomError::InvalidSplit { .. })
            ));
        }
        let bad = QuadBezier::new(p(0.0, f64::NAN), p(1.0, 1.0), p(2.0, 0.0));
        assert!(matches!(
            qbcifs_maps(&bad, 0.5),
            Err(GeomError::NonFinite { .. })
        ));
    }
}

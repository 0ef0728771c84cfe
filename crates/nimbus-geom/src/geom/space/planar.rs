//! The planar rule: the maps of a quadratic Bézier curve in R³.
//!
//! A quadratic Q0, Q1, Q2 lies in a plane, and three points are no affine frame of R³, so its
//! maps are not unique. nimbus takes the 2-D QBCIFS maps A1, A2 of the curve in its plane
//! (collinear rules included, see [`crate::geom::qbcifs_maps`]) and scales the plane's unit
//! normal n by u³ in w1 and (1 - u)³ in w2:
//!
//! w1(x + s n) = A1(x) + u³ s n for x in the plane (through Q0), and likewise w2.
//!
//! # Why u³: the degree-elevated cubic
//!
//! Raise the quadratic to degree 3: P0 = Q0, P1 = (Q0 + 2 Q1) / 3, P2 = (2 Q1 + Q2) / 3, P3 = Q2.
//! The four points are coplanar, so the cubic construction has no unique maps either. Lift one
//! of them, P_k, off the plane by h n (h != 0): the control frame is now non-coplanar and the
//! cubic maps M1, M2 are unique. Write the lifted curve in the power basis,
//! C(t) = c0 + c1 t + c2 t² + c3 t³. Since an affine map commutes with Bézier evaluation and
//! M1(C(t)) = C(u t), comparing powers of t gives M1 c_j = u^j c_j for the linear part: M1 has
//! eigenvectors c1, c2, c3 with eigenvalues u, u², u³. The lifted curve is
//! C(t) = Q(t) + h B_k(t) n with B_k the k-th cubic Bernstein polynomial, whose t³ coefficient
//! (-1)^(3-k) C(3, k) is never zero, while Q(t) has none. So c3 is a non-zero multiple of n, and
//!
//! - M1 n = u³ n, for every k and every h: the normal scale is u³;
//! - c_j = q_j + h b_kj n for j = 1, 2 (q_j the quadratic's in-plane power coefficients), so
//!   M1 q_j = u^j q_j + h b_kj (u^j - u³) n: projected onto the plane, M1 acts on in-plane vectors
//!   as u^j on q_j, which is A1 (the 2-D maps have the same eigen-structure, c.f. the 2-D docs).
//!   The fixed point of M1 is the lifted P0 when k = 0 and Q0 otherwise, whose projection is Q0.
//!
//! Hence M1 = W1 + h K1 with K1 a coupling that sends in-plane vectors along n: the lifted maps
//! agree with the planar rule in their normal scale and in their action projected onto the
//! plane, exactly, and converge to it as the lift h tends to 0 (for any k). The same holds for
//! w2 with 1 - u and the frame about P3. The module's tests check all three statements against
//! the cubic construction. The planar rule leaves the plane invariant, so its attractor is the
//! curve itself, as in 2-D.
//!
//! # Which plane
//!
//! The plane is spanned by the chord Q2 - Q0 and Q1 - Q0. When the three points are collinear
//! (or two coincide), any plane through the line would do; nimbus takes the one whose normal is
//! nearest to +z (falling back to +x for a line along z), so a 2-D scene written with z = 0 gets
//! exactly its 2-D maps in the x-y plane.

use glam::{DAffine2, DAffine3, DMat3, DVec2, DVec3};

use crate::geom::{GeomError, MapKind, QuadBezier, qbcifs_maps};

/// Relative size under which a vector counts as zero (against the curve's diameter).
const EPS: f64 = 1e-12;

/// The planar-rule maps of the quadratic `q` split at `u`, with the 2-D kind of its maps.
///
/// # Errors
/// As [`qbcifs_maps`]: a split outside (0, 1) or non-finite points.
pub fn planar_maps(q: [DVec3; 3], u: f64) -> Result<(DAffine3, DAffine3, MapKind), GeomError> {
    let frame = plane_frame(q);
    let to_plane = |p: DVec3| {
        let d = p - q[0];
        DVec2::new(d.dot(frame.x_axis), d.dot(frame.y_axis))
    };
    let flat = QuadBezier::new(to_plane(q[0]), to_plane(q[1]), to_plane(q[2]));
    let maps = qbcifs_maps(&flat, u)?;
    let lift = |a: &DAffine2, s: f64| {
        let m = a.matrix2;
        let local = DMat3::from_cols(
            DVec3::new(m.x_axis.x, m.x_axis.y, 0.0),
            DVec3::new(m.y_axis.x, m.y_axis.y, 0.0),
            DVec3::new(0.0, 0.0, s),
        );
        let lin = frame * local * frame.transpose();
        let t = frame * DVec3::new(a.translation.x, a.translation.y, 0.0);
        DAffine3::from_mat3_translation(lin, q[0] + t - lin * q[0])
    };
    let v = 1.0 - u;
    Ok((
        lift(&maps.w1, u * u * u),
        lift(&maps.w2, v * v * v),
        maps.kind,
    ))
}

/// An orthonormal frame (e1, e2, n) of the curve's plane, as the columns of a rotation.
pub fn plane_frame(q: [DVec3; 3]) -> DMat3 {
    let diameter = q[0]
        .distance(q[1])
        .max(q[1].distance(q[2]))
        .max(q[0].distance(q[2]));
    let tiny = EPS * diameter.max(f64::MIN_POSITIVE);
    let chord = q[2] - q[0];
    let side = q[1] - q[0];
    let e1 = if chord.length() > tiny {
        chord.normalize()
    } else if side.length() > tiny {
        side.normalize()
    } else {
        DVec3::X
    };
    let cross = e1.cross(side);
    let n = if chord.length() > tiny && cross.length() > tiny {
        cross.normalize()
    } else {
        normal_nearest_z(e1)
    };
    DMat3::from_cols(e1, n.cross(e1), n)
}

/// The unit vector perpendicular to `e` (unit) nearest to +z, or to +x when `e` is along z.
fn normal_nearest_z(e: DVec3) -> DVec3 {
    let z = DVec3::Z - e.dot(DVec3::Z) * e;
    if z.length() > 1e-6 {
        z.normalize()
    } else {
        (DVec3::X - e.dot(DVec3::X) * e).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::space::{SpaceCurve, cubic_maps};

    fn quad() -> [DVec3; 3] {
        [
            DVec3::new(-1.0, 0.5, 2.0),
            DVec3::new(1.5, 3.0, -1.0),
            DVec3::new(4.0, -1.0, 0.5),
        ]
    }

    fn lin_dist(a: DMat3, b: DMat3) -> f64 {
        let d = a - b;
        d.x_axis
            .length()
            .max(d.y_axis.length())
            .max(d.z_axis.length())
    }

    #[test]
    fn attractor_of_the_planar_rule_is_the_curve() {
        let q = quad();
        let c = SpaceCurve::Quadratic(q);
        let u = 0.37;
        let (w1, w2, kind) = planar_maps(q, u).unwrap();
        assert_eq!(kind, MapKind::Exact);
        let tol = 1e-9 * c.diameter();
        for i in 0..=16 {
            let t = f64::from(i) / 16.0;
            assert!(w1.transform_point3(c.eval(t)).distance(c.eval(u * t)) < tol);
            assert!(
                w2.transform_point3(c.eval(t))
                    .distance(c.eval(u + (1.0 - u) * t))
                    < tol
            );
        }
    }

    #[test]
    fn planar_rule_agrees_with_the_lifted_elevated_cubic() {
        let q = quad();
        let frame = plane_frame(q);
        let n = frame.z_axis;
        let elevated = SpaceCurve::Quadratic(q).elevated();
        for u in [0.2, 0.5, 0.73] {
            let (p1, p2, _) = planar_maps(q, u).unwrap();
            let scales = [u * u * u, (1.0 - u).powi(3)];
            for k in 0..4 {
                let mut last_gap = f64::INFINITY;
                for h in [1e-1, -1e-2, 1e-3, -1e-4] {
                    let mut lifted = elevated;
                    lifted[k] += h * n;
                    let m = cubic_maps(&SpaceCurve::Cubic(lifted), u).unwrap();
                    for ((cubic, planar), s) in [(m.w1, p1), (m.w2, p2)].into_iter().zip(scales) {
                        // The normal scale is exact for any lift.
                        assert!((cubic.matrix3 * n - s * n).length() < 1e-9, "k {k} h {h}");
                        // Projected onto the plane, the maps agree on the plane's points.
                        for t in [0.0, 0.4, 1.0] {
                            let x = SpaceCurve::Quadratic(q).eval(t)
                                + DVec3::new(0.3, -0.2, 0.1).cross(n);
                            let x = x - (x - q[0]).dot(n) * n;
                            let a = cubic.transform_point3(x);
                            let a = a - (a - q[0]).dot(n) * n;
                            assert!(a.distance(planar.transform_point3(x)) < 1e-9, "k {k} h {h}");
                        }
                        // The remaining in-plane-to-normal coupling is proportional to the lift.
                        let gap = lin_dist(cubic.matrix3, planar.matrix3);
                        assert!(gap < 10.0 * h.abs(), "k {k} h {h}: gap {gap}");
                        last_gap = last_gap.min(gap);
                    }
                }
                assert!(last_gap < 1e-3);
            }
        }
    }

    #[test]
    fn a_curve_in_the_xy_plane_keeps_its_2d_maps() {
        let flat = [
            DVec2::new(-10.0, 0.0),
            DVec2::new(0.0, -1.5),
            DVec2::new(10.0, -3.0),
        ];
        for pts in [flat, [flat[0], DVec2::new(0.0, 1.0), flat[2]]] {
            let q = pts.map(|p| p.extend(0.0));
            let (w1, w2, kind) = planar_maps(q, 0.4).unwrap();
            let two = qbcifs_maps(&QuadBezier::new(pts[0], pts[1], pts[2]), 0.4).unwrap();
            assert_eq!(kind, two.kind);
            for x in [DVec2::new(1.0, 2.0), DVec2::new(-4.0, 0.5)] {
                assert!(
                    w1.transform_point3(x.extend(0.0))
                        .distance(two.w1.transform_point2(x).extend(0.0))
                        < 1e-12
                );
                assert!(
                    w2.transform_point3(x.extend(0.0))
                        .distance(two.w2.transform_point2(x).extend(0.0))
                        < 1e-12
                );
            }
            assert!((w1.matrix3 * DVec3::Z - 0.064 * DVec3::Z).length() < 1e-12);
        }
    }
}

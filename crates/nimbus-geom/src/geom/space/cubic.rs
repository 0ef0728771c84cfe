//! The maps of a space curve: exact affine maps of R³ for a cubic Bézier curve whose four control
//! points are not coplanar, and the dispatch to the planar rule and the least-squares fit.
//!
//! Four non-coplanar points are an affine frame of R³, so for the cubic P0..P3 split at u by de
//! Casteljau into (L0..L3) and (R0..R3) there is exactly one affine map w1 with w1(P_i) = L_i and
//! one w2 with w2(P_i) = R_i. An affine map commutes with Bézier evaluation (it preserves
//! barycentric combinations), so w1(B(t)) = B(u t) and w2(B(t)) = B(u + (1 - u) t): the curve is
//! the attractor of {w1, w2}, exactly as in the 2-D QBCIFS theorem. In the frame about P0 the
//! linear part of w1 solves M [P1 - P0, P2 - P0, P3 - P0] = [L1 - L0, L2 - L0, L3 - L0]; its
//! eigenvalues are u, u², u³ (the power-basis coefficients of the curve are its eigenvectors).
//! w2 is the same about P3 with 1 - u.
//!
//! Other cases, by [`SpaceMapKind`]:
//!
//! - a quadratic, or a cubic that is a raised quadratic (third difference
//!   P3 - 3 P2 + 3 P1 - P0 = 0, to 1e-9 of the diameter, so thirds typed as decimals count):
//!   the planar rule of [`super::planar`]. Such a cubic is coplanar (or, within the
//!   tolerance, so nearly coplanar that its exact maps would shear like 1 / offset);
//! - a coplanar cubic that is not a raised quadratic: no two affine maps have it as attractor
//!   (the cubic term of its power form lies in the plane, so w1 would need a fourth eigenvector in
//!   a 2-D plane); the least-squares fit of the four point pairs, whose attractor is not the
//!   curve, and a warning naming it.
//!
//! The frame counts as coplanar when its 2-norm condition number exceeds 1e12; above 1e6 the
//! exact maps are kept but their shear is large, and the pooled IFS warns that the frame is
//! nearly flat.

use glam::{DAffine3, DMat3, DVec3};

use super::SpaceCurve;
use super::fit::fit_affine3;
use super::planar::planar_maps;
use super::sym3::condition_number;
use crate::geom::spaces::{Space3, SplitMaps, check_split};
use crate::geom::{GeomError, LeastSquaresFit, MapKind};

/// Condition number of the control frame above which the cubic counts as coplanar.
pub const COPLANAR_CONDITION: f64 = 1e12;
/// Condition number above which the frame is reported as nearly flat.
pub const NEAR_FLAT_CONDITION: f64 = 1e6;
/// Third difference (over the diameter) under which a coplanar cubic is a raised quadratic.
const RAISED_EPS: f64 = 1e-9;

/// How the maps of a space curve were obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpaceMapKind {
    /// A non-coplanar cubic: the unique maps of its control frame.
    Exact {
        /// The 2-norm condition number of [P1 - P0, P2 - P0, P3 - P0].
        condition: f64,
    },
    /// The planar rule: a quadratic, or a cubic that is a raised quadratic.
    Planar {
        /// How the 2-D maps in the curve's plane were obtained.
        kind: MapKind,
        /// Whether the curve was given as a (coplanar, raised) cubic.
        raised: bool,
    },
    /// A coplanar cubic that is not a raised quadratic: least squares; the attractor is not the
    /// curve.
    LeastSquares,
}

/// Why a space curve's maps may not draw the curve well.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpaceFit {
    /// A planar (raised) quadratic whose planar maps are a least-squares fit.
    Planar(LeastSquaresFit),
    /// Four coplanar control points that are not a raised quadratic: a least-squares fit.
    CoplanarCubic,
    /// An exact cubic whose control frame is nearly flat.
    NearlyFlat {
        /// The frame's condition number (above 1e6).
        condition: f64,
    },
}

impl std::fmt::Display for SpaceFit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpaceFit::Planar(fit) => write!(f, "{fit}"),
            SpaceFit::CoplanarCubic => f.write_str(
                "its four control points are coplanar but it is not a raised quadratic, so no \
                 two affine maps have it as attractor; using a least-squares fit whose attractor \
                 is not the curve",
            ),
            SpaceFit::NearlyFlat { condition } => write!(
                f,
                "its control frame is nearly flat (condition number {condition:.2e} > 1e6), so \
                 its maps shear strongly and the cloud may sprawl; move a control point off the \
                 plane of the others"
            ),
        }
    }
}

/// The two maps of a space curve: w1 fixes B(0), w2 fixes B(1).
pub type SpaceMaps = SplitMaps<Space3>;

/// Builds the maps of `curve` split at `u`.
///
/// # Errors
/// [`GeomError::InvalidSplit`] when u is not in (0, 1), [`GeomError::NonFinite`] for NaN or
/// infinite control points.
pub fn cubic_maps(curve: &SpaceCurve, u: f64) -> Result<SpaceMaps, GeomError> {
    check_split(u, curve.is_finite(), || {
        format!("control points {:?}", curve.points())
    })?;
    let p = match *curve {
        SpaceCurve::Quadratic(q) => return planar(q, u, false),
        SpaceCurve::Cubic(p) => p,
    };
    let diameter = curve.diameter();
    let third = p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0];
    if third.length() <= RAISED_EPS * diameter || diameter == 0.0 {
        // A raised quadratic to within the input's precision (P1 and P2 at thirds typed as
        // decimals, say). Both (3 P1 - P0) / 2 and (3 P2 - P3) / 2 are the quadratic's middle
        // point; average them.
        let middle = 0.25 * (3.0 * p[1] - p[0] + 3.0 * p[2] - p[3]);
        return planar([p[0], middle, p[3]], u, true);
    }
    let frame = DMat3::from_cols(p[1] - p[0], p[2] - p[0], p[3] - p[0]);
    let condition = condition_number(frame);
    if condition <= COPLANAR_CONDITION {
        return Ok(exact(curve, p, u, condition));
    }
    let (left, right) = curve.split(u);
    Ok(SpaceMaps {
        w1: fit_affine3(&p, &left),
        w2: fit_affine3(&p, &right),
        kind: SpaceMapKind::LeastSquares,
    })
}

fn planar(q: [DVec3; 3], u: f64, raised: bool) -> Result<SpaceMaps, GeomError> {
    let (w1, w2, kind) = planar_maps(q, u)?;
    Ok(SpaceMaps {
        w1,
        w2,
        kind: SpaceMapKind::Planar { kind, raised },
    })
}

/// The unique maps of a non-coplanar cubic, each solved in the frame of its fixed point.
fn exact(curve: &SpaceCurve, p: [DVec3; 4], u: f64, condition: f64) -> SpaceMaps {
    let (l, r) = curve.split(u);
    let about = |centre: DVec3, from: [DVec3; 3], to: [DVec3; 3]| {
        let m = DMat3::from_cols(to[0], to[1], to[2])
            * DMat3::from_cols(from[0], from[1], from[2]).inverse();
        DAffine3::from_mat3_translation(m, centre - m * centre)
    };
    let w1 = about(
        p[0],
        [1, 2, 3].map(|i| p[i] - p[0]),
        [1, 2, 3].map(|i| l[i] - l[0]),
    );
    let w2 = about(
        p[3],
        [0, 1, 2].map(|i| p[i] - p[3]),
        [0, 1, 2].map(|i| r[i] - r[3]),
    );
    SpaceMaps {
        w1,
        w2,
        kind: SpaceMapKind::Exact { condition },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// splitmix64 for deterministic test inputs.
    struct Gen(u64);
    impl Gen {
        fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn point(&mut self) -> DVec3 {
            DVec3::new(self.next_f64(), self.next_f64(), self.next_f64()) * 20.0
                - DVec3::splat(10.0)
        }
    }

    #[test]
    fn theorem_holds_for_500_random_cubics() {
        let mut g = Gen(17);
        let mut checked = 0;
        while checked < 500 {
            let c = SpaceCurve::Cubic([g.point(), g.point(), g.point(), g.point()]);
            let u = 0.02 + 0.96 * g.next_f64();
            let maps = cubic_maps(&c, u).unwrap();
            let SpaceMapKind::Exact { condition } = maps.kind else {
                panic!("random cubic {c:?} not exact: {:?}", maps.kind);
            };
            // Skip the rare nearly flat frame: its maps are exact but ill-conditioned.
            if condition > NEAR_FLAT_CONDITION {
                continue;
            }
            checked += 1;
            let tol = 1e-9 * c.diameter();
            for i in 0..=16 {
                let t = f64::from(i) / 16.0;
                let b = c.eval(t);
                assert!(
                    maps.w1.transform_point3(b).distance(c.eval(u * t)) < tol,
                    "{c:?} u {u} t {t}"
                );
                assert!(
                    maps.w2
                        .transform_point3(b)
                        .distance(c.eval(u + (1.0 - u) * t))
                        < tol,
                    "{c:?} u {u} t {t}"
                );
            }
            assert!(maps.w1.transform_point3(c.start()).distance(c.start()) < tol);
            assert!(maps.w2.transform_point3(c.end()).distance(c.end()) < tol);
        }
    }

    #[test]
    fn linear_parts_have_eigenvalues_u_u2_u3() {
        let c = SpaceCurve::Cubic([
            DVec3::ZERO,
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(3.0, 0.0, 2.0),
            DVec3::new(1.0, -1.0, 4.0),
        ]);
        let u: f64 = 0.3;
        let m = cubic_maps(&c, u).unwrap();
        for (w, s) in [(m.w1, u), (m.w2, 1.0 - u)] {
            let a = w.matrix3;
            let trace = a.x_axis.x + a.y_axis.y + a.z_axis.z;
            assert!((a.determinant() - s.powi(6)).abs() < 1e-12);
            assert!((trace - (s + s * s + s * s * s)).abs() < 1e-12);
        }
    }

    #[test]
    fn fixed_points_are_the_end_points() {
        let c = SpaceCurve::Cubic([
            DVec3::new(-3.0, 1.0, 0.0),
            DVec3::new(0.0, 4.0, 1.0),
            DVec3::new(2.0, -2.0, 3.0),
            DVec3::new(5.0, 0.0, -1.0),
        ]);
        let m = cubic_maps(&c, 0.6).unwrap();
        let fixed = |w: DAffine3| (DMat3::IDENTITY - w.matrix3).inverse() * w.translation;
        assert!(fixed(m.w1).distance(c.start()) < 1e-12);
        assert!(fixed(m.w2).distance(c.end()) < 1e-12);
    }

    #[test]
    fn raised_quadratic_takes_the_planar_rule() {
        let q = [
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(1.0, 3.0, 2.0),
            DVec3::new(4.0, 0.0, -1.0),
        ];
        let raised = SpaceCurve::Cubic(SpaceCurve::Quadratic(q).elevated());
        let m = cubic_maps(&raised, 0.45).unwrap();
        assert_eq!(
            m.kind,
            SpaceMapKind::Planar {
                kind: MapKind::Exact,
                raised: true
            }
        );
        let direct = cubic_maps(&SpaceCurve::Quadratic(q), 0.45).unwrap();
        assert!((m.w1.matrix3 - direct.w1.matrix3).abs_diff_eq(DMat3::ZERO, 1e-12));
        assert!((m.w2.translation - direct.w2.translation).length() < 1e-12);
    }

    #[test]
    fn a_raised_quadratic_typed_in_decimals_is_still_one() {
        let c = SpaceCurve::Cubic([
            DVec3::new(-5.0, -3.0, 0.0),
            DVec3::new(-1.666_666_666_7, -1.0, 1.666_666_666_7),
            DVec3::new(1.666_666_666_7, 1.0, 3.333_333_333_3),
            DVec3::new(5.0, 3.0, 5.0),
        ]);
        let m = cubic_maps(&c, 0.5).unwrap();
        assert!(
            matches!(m.kind, SpaceMapKind::Planar { raised: true, .. }),
            "{:?}",
            m.kind
        );
        assert!(super::super::operator_norm3(m.w1.matrix3) <= 0.5 + 1e-9);
    }

    #[test]
    fn coplanar_cubic_falls_back_to_least_squares() {
        let c = SpaceCurve::Cubic([
            DVec3::ZERO,
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(3.0, 2.0, 0.0),
            DVec3::new(3.0, -1.0, 0.0),
        ]);
        let m = cubic_maps(&c, 0.5).unwrap();
        assert_eq!(m.kind, SpaceMapKind::LeastSquares);
        assert!(m.w1.matrix3.is_finite() && m.w1.translation.is_finite());
    }

    #[test]
    fn condition_number_measures_flatness() {
        let flat_by = |h: f64| {
            SpaceCurve::Cubic([
                DVec3::ZERO,
                DVec3::new(1.0, 2.0, 0.0),
                DVec3::new(3.0, 2.0, h),
                DVec3::new(3.0, -1.0, 0.0),
            ])
        };
        let cond = |h| match cubic_maps(&flat_by(h), 0.5).unwrap().kind {
            SpaceMapKind::Exact { condition } => condition,
            other => panic!("{other:?}"),
        };
        assert!(cond(1.0) < 100.0);
        assert!(cond(1e-8) > NEAR_FLAT_CONDITION && cond(1e-8) < COPLANAR_CONDITION);
        // The condition number grows like 1 / h.
        let ratio = cond(1e-4) / cond(1e-5);
        assert!((ratio - 0.1).abs() < 0.01, "ratio {ratio}");
    }

    #[test]
    fn bad_split_and_non_finite_points_are_errors() {
        let c = SpaceCurve::Cubic([DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z]);
        for u in [0.0, 1.0, f64::NAN] {
            assert!(matches!(
                cubic_maps(&c, u),
                Err(GeomError::InvalidSplit { .. })
            ));
        }
        let bad = SpaceCurve::Cubic([
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.0, f64::INFINITY, 0.0),
            DVec3::Z,
        ]);
        assert!(matches!(
            cubic_maps(&bad, 0.5),
            Err(GeomError::NonFinite { .. })
        ));
    }
}

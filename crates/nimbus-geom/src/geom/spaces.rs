//! The two spaces the cloud engine works in, the plane and 3-D space, behind one [`Space`] trait:
//! what a pooled IFS, its convergence check and the chaos game need to know of a space (its
//! points and affine maps, how a map acts, contracts and where it is fixed), and which curves
//! split into two maps of it.
//!
//! Everything above this trait ([`super::Ifs`], the frame IFS, the chaos game) is written once
//! for both spaces.

use std::fmt::{Debug, Display};

use glam::{DAffine2, DAffine3, DMat2, DMat3, DVec2, DVec3};

use super::space::{
    NEAR_FLAT_CONDITION, SpaceCurve, SpaceFit, SpaceMapKind, cubic_maps, operator_norm3,
};
use super::{GeomError, LeastSquaresFit, MapKind, QuadBezier, qbcifs_maps};

/// A Euclidean space of the engine: its points, its affine maps and what they do.
pub trait Space: Copy + Debug + Default + Send + Sync + 'static {
    /// A point (and a tangent vector).
    type Point: Copy + Debug + PartialEq + Send + Sync;
    /// An affine map of the space.
    type Map: Copy + Debug + PartialEq + Send + Sync;
    /// How a curve's two maps were obtained (exact, a collinear rule, a fit, ...).
    type Kind: Copy + Debug + PartialEq + Send + Sync;
    /// Why a curve's maps may not draw the curve well (a warning).
    type Fit: Copy + Debug + PartialEq + Display;
    /// The identity map.
    const IDENTITY: Self::Map;
    /// The start of the Lyapunov estimate's tangent vector (not along any axis, so no map's
    /// invariant subspace holds it by accident).
    const TANGENT: Self::Point;
    /// `m` applied to the point `p`.
    fn apply(m: &Self::Map, p: Self::Point) -> Self::Point;
    /// The linear part of `m` applied to the vector `v`.
    fn apply_linear(m: &Self::Map, v: Self::Point) -> Self::Point;
    /// `a` after `b`.
    fn compose(a: &Self::Map, b: &Self::Map) -> Self::Map;
    /// The inverse of `m`.
    fn inverse(m: &Self::Map) -> Self::Map;
    /// The wind's shear of the space: (x, h) -> (x + s h, h), h the height (y in the plane, z
    /// in space); the other coordinates are kept.
    fn shear(s: f64) -> Self::Map;
    /// The largest singular value of `m`'s linear part.
    fn operator_norm(m: &Self::Map) -> f64;
    /// The fixed point of `m`, when its linear part does not have eigenvalue 1.
    fn fixed_point(m: &Self::Map) -> Option<Self::Point>;
    /// Euclidean length of a vector.
    fn length(v: Self::Point) -> f64;
    /// `v` times `s`.
    fn scaled(v: Self::Point, s: f64) -> Self::Point;
    /// Whether every coordinate is finite.
    fn is_finite(p: Self::Point) -> bool;
    /// The warning a curve's maps deserve, if any.
    fn fit(kind: &Self::Kind) -> Option<Self::Fit>;
}

/// A curve that is the attractor of two affine maps of its space, split at u (the QBCIFS
/// theorem for quadratic Bézier curves in the plane, its cubic and planar versions in space).
pub trait SplitCurve: Clone + Debug + PartialEq + Send + Sync {
    /// The space the curve lives in.
    type Space: Space;
    /// The maps w1 (onto the part for t in [0, u]) and w2 (onto [u, 1]), and how they were
    /// obtained.
    ///
    /// # Errors
    /// [`GeomError::InvalidSplit`] for u outside (0, 1), [`GeomError::NonFinite`] for
    /// non-finite control points.
    fn split_maps(&self, u: f64) -> Result<SplitMaps<Self::Space>, GeomError>;
}

/// The two maps of one curve and how they were obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitMaps<S: Space> {
    /// Sends the curve onto its part for t in [0, u]; fixes B(0).
    pub w1: S::Map,
    /// Sends the curve onto its part for t in [u, 1]; fixes B(1).
    pub w2: S::Map,
    /// How they were obtained.
    pub kind: S::Kind,
}

/// The plane, R².
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Plane;

/// Space, R³.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Space3;

impl Space for Plane {
    type Point = DVec2;
    type Map = DAffine2;
    type Kind = MapKind;
    type Fit = LeastSquaresFit;
    const IDENTITY: DAffine2 = DAffine2::IDENTITY;
    const TANGENT: DVec2 = DVec2::new(1.0, 0.618_033_988_75);

    fn apply(m: &DAffine2, p: DVec2) -> DVec2 {
        m.transform_point2(p)
    }
    fn apply_linear(m: &DAffine2, v: DVec2) -> DVec2 {
        m.matrix2 * v
    }
    fn compose(a: &DAffine2, b: &DAffine2) -> DAffine2 {
        *a * *b
    }
    fn inverse(m: &DAffine2) -> DAffine2 {
        m.inverse()
    }
    fn shear(s: f64) -> DAffine2 {
        DAffine2::from_mat2(glam::DMat2::from_cols(DVec2::X, DVec2::new(s, 1.0)))
    }
    fn operator_norm(m: &DAffine2) -> f64 {
        operator_norm(m.matrix2)
    }
    fn fixed_point(m: &DAffine2) -> Option<DVec2> {
        let a = DMat2::IDENTITY - m.matrix2;
        (a.determinant().abs() > 1e-300).then(|| a.inverse() * m.translation)
    }
    fn length(v: DVec2) -> f64 {
        v.length()
    }
    fn scaled(v: DVec2, s: f64) -> DVec2 {
        v * s
    }
    fn is_finite(p: DVec2) -> bool {
        p.is_finite()
    }
    fn fit(kind: &MapKind) -> Option<LeastSquaresFit> {
        match *kind {
            MapKind::LeastSquares { lambda } if lambda.is_nan() => {
                Some(LeastSquaresFit::CoincidentEnds)
            }
            MapKind::LeastSquares { lambda } => Some(LeastSquaresFit::CollinearOutside { lambda }),
            _ => None,
        }
    }
}

impl Space for Space3 {
    type Point = DVec3;
    type Map = DAffine3;
    type Kind = SpaceMapKind;
    type Fit = SpaceFit;
    const IDENTITY: DAffine3 = DAffine3::IDENTITY;
    const TANGENT: DVec3 = DVec3::new(1.0, 0.618_033_988_75, 0.381_966_011_25);

    fn apply(m: &DAffine3, p: DVec3) -> DVec3 {
        m.transform_point3(p)
    }
    fn apply_linear(m: &DAffine3, v: DVec3) -> DVec3 {
        m.matrix3 * v
    }
    fn compose(a: &DAffine3, b: &DAffine3) -> DAffine3 {
        *a * *b
    }
    fn inverse(m: &DAffine3) -> DAffine3 {
        m.inverse()
    }
    fn shear(s: f64) -> DAffine3 {
        DAffine3::from_mat3(glam::DMat3::from_cols(
            DVec3::X,
            DVec3::Y,
            DVec3::new(s, 0.0, 1.0),
        ))
    }
    fn operator_norm(m: &DAffine3) -> f64 {
        operator_norm3(m.matrix3)
    }
    fn fixed_point(m: &DAffine3) -> Option<DVec3> {
        let a = DMat3::IDENTITY - m.matrix3;
        (a.determinant().abs() > 1e-300).then(|| a.inverse() * m.translation)
    }
    fn length(v: DVec3) -> f64 {
        v.length()
    }
    fn scaled(v: DVec3, s: f64) -> DVec3 {
        v * s
    }
    fn is_finite(p: DVec3) -> bool {
        p.is_finite()
    }
    fn fit(kind: &SpaceMapKind) -> Option<SpaceFit> {
        match *kind {
            SpaceMapKind::LeastSquares => Some(SpaceFit::CoplanarCubic),
            SpaceMapKind::Exact { condition } if condition > NEAR_FLAT_CONDITION => {
                Some(SpaceFit::NearlyFlat { condition })
            }
            SpaceMapKind::Planar { kind, .. } => Plane::fit(&kind).map(SpaceFit::Planar),
            SpaceMapKind::Exact { .. } => None,
        }
    }
}

impl SplitCurve for QuadBezier {
    type Space = Plane;
    fn split_maps(&self, u: f64) -> Result<SplitMaps<Plane>, GeomError> {
        qbcifs_maps(self, u)
    }
}

impl SplitCurve for SpaceCurve {
    type Space = Space3;
    fn split_maps(&self, u: f64) -> Result<SplitMaps<Space3>, GeomError> {
        cubic_maps(self, u)
    }
}

/// The fixed point of an affine map of the plane, when its linear part does not have
/// eigenvalue 1 (see [`Space::fixed_point`]).
pub fn fixed_point(m: &DAffine2) -> Option<DVec2> {
    Plane::fixed_point(m)
}

/// The largest singular value of a 2x2 matrix.
pub fn operator_norm(m: DMat2) -> f64 {
    let ata = m.transpose() * m;
    let (a, b, d) = (ata.x_axis.x, ata.y_axis.x, ata.y_axis.y);
    let mean = 0.5 * (a + d);
    let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    (mean + radius).sqrt()
}

/// The check every split starts with, in either space: u inside (0, 1), finite control points
/// (`points` describes them for the error).
pub(crate) fn check_split(
    u: f64,
    finite: bool,
    points: impl FnOnce() -> String,
) -> Result<(), GeomError> {
    if !(u > 0.0 && u < 1.0) {
        return Err(GeomError::InvalidSplit { u });
    }
    if !finite {
        return Err(GeomError::NonFinite { what: points() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_points_are_fixed_in_both_spaces() {
        let m2 =
            DAffine2::from_scale_angle_translation(DVec2::splat(0.5), 0.3, DVec2::new(2.0, 1.0));
        let p = Plane::fixed_point(&m2).unwrap();
        assert!(Plane::apply(&m2, p).distance(p) < 1e-12);
        let m3 = DAffine3::from_scale_rotation_translation(
            DVec3::splat(0.4),
            glam::DQuat::from_rotation_y(0.7),
            DVec3::new(1.0, -2.0, 3.0),
        );
        let q = Space3::fixed_point(&m3).unwrap();
        assert!(Space3::apply(&m3, q).distance(q) < 1e-12);
        // A translation has no fixed point.
        assert!(Plane::fixed_point(&DAffine2::from_translation(DVec2::X)).is_none());
    }

    #[test]
    fn norms_agree_between_a_plane_map_and_its_lift() {
        let m = DMat2::from_cols(DVec2::new(0.5, 0.0), DVec2::new(2.0, 0.25));
        let lifted = DMat3::from_cols(m.x_axis.extend(0.0), m.y_axis.extend(0.0), DVec3::Z * 0.1);
        let a = Plane::operator_norm(&DAffine2::from_mat2(m));
        let b = Space3::operator_norm(&DAffine3::from_mat3(lifted));
        assert!((a - b).abs() < 1e-12 && a > 1.0);
    }
}

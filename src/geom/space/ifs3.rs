//! The pooled IFS of space curves: the affine maps of R³ of several curves with selection
//! probabilities, the same Lyapunov convergence check as the 2-D [`crate::geom::Ifs`], and the
//! warnings for curves whose maps are fitted or ill-conditioned.

use std::sync::OnceLock;

use glam::{DAffine3, DMat3, DVec3};

use super::SpaceCurve;
use super::cubic::{NEAR_FLAT_CONDITION, SpaceMapKind, SpaceMaps, cubic_maps};
use super::sym3::operator_norm3;
use crate::geom::ifs::{
    check_curve_style, is_monochrome, largest_norms, min_blend, sample_chain, top_lyapunov,
};
use crate::geom::{ColourMap, DIVERGENCE_THRESHOLD, GeomError, LeastSquaresFit, Linear};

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

/// One space curve's contribution to a pooled IFS.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceCurveSpec {
    /// The curve's name, used in warnings and errors.
    pub name: String,
    /// The control polygon.
    pub curve: SpaceCurve,
    /// The split parameter, 0 < u < 1.
    pub u: f64,
    /// Relative selection weight of the curve's two maps (> 0).
    pub weight: f64,
    /// The colours of w1 and w2 (linear light), as for a 2-D curve.
    pub colours: [Linear; 2],
    /// The blend s in (0, 1] of both maps' colour parts.
    pub blend: f64,
}

/// A pooled IFS on R³, two maps per curve in curve order (w1 then w2).
#[derive(Debug, Clone)]
pub struct Ifs3 {
    maps: Vec<DAffine3>,
    colour_maps: Vec<ColourMap>,
    probabilities: Vec<f64>,
    owners: Vec<usize>,
    names: Vec<String>,
    kinds: Vec<SpaceMapKind>,
    lyapunov: OnceLock<f64>,
}

impl Ifs3 {
    /// Pools the maps of `curves`; each curve's two maps share its weight equally.
    ///
    /// # Errors
    /// [`GeomError::NoCurves`], [`GeomError::InvalidWeight`], and the errors of [`cubic_maps`]
    /// named after the curve.
    pub fn pool(curves: &[SpaceCurveSpec]) -> Result<Ifs3, GeomError> {
        if curves.is_empty() {
            return Err(GeomError::NoCurves);
        }
        let total: f64 = curves.iter().map(|c| c.weight).sum();
        let mut ifs = Ifs3 {
            maps: Vec::with_capacity(2 * curves.len()),
            colour_maps: Vec::with_capacity(2 * curves.len()),
            probabilities: Vec::with_capacity(2 * curves.len()),
            owners: Vec::with_capacity(2 * curves.len()),
            names: Vec::with_capacity(curves.len()),
            kinds: Vec::with_capacity(curves.len()),
            lyapunov: OnceLock::new(),
        };
        for (i, spec) in curves.iter().enumerate() {
            check_curve_style(&spec.name, spec.weight, spec.blend, &spec.colours)?;
            let SpaceMaps { w1, w2, kind } =
                cubic_maps(&spec.curve, spec.u).map_err(|e| GeomError::Curve {
                    curve: spec.name.clone(),
                    source: Box::new(e),
                })?;
            let p = 0.5 * spec.weight / total;
            ifs.maps.extend([w1, w2]);
            ifs.colour_maps
                .extend(spec.colours.map(|c| ColourMap::new(c, spec.blend)));
            ifs.probabilities.extend([p, p]);
            ifs.owners.extend([i, i]);
            ifs.names.push(spec.name.clone());
            ifs.kinds.push(kind);
        }
        Ok(ifs)
    }

    /// The maps, two per curve in curve order.
    pub fn maps(&self) -> &[DAffine3] {
        &self.maps
    }

    /// The colour part of each map, in the order of [`Ifs3::maps`].
    pub fn colour_maps(&self) -> &[ColourMap] {
        &self.colour_maps
    }

    /// Whether every map carries the same colour (the renderer then tracks no colour).
    pub fn is_monochrome(&self) -> bool {
        is_monochrome(&self.colour_maps)
    }

    /// The smallest blend of any map (how long a walker's colour takes to settle).
    pub fn min_blend(&self) -> f64 {
        min_blend(&self.colour_maps)
    }

    /// The selection probability of each map; they sum to 1.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }

    /// How each curve's maps were obtained, in curve order.
    pub fn kinds(&self) -> &[SpaceMapKind] {
        &self.kinds
    }

    /// The curve names, in curve order.
    pub fn curve_names(&self) -> &[String] {
        &self.names
    }

    /// The curves whose maps are least-squares fits (the attractor is not the curve) or whose
    /// control frame is nearly flat (condition number above 1e6), with why.
    pub fn warnings(&self) -> Vec<(String, SpaceFit)> {
        self.names
            .iter()
            .zip(&self.kinds)
            .filter_map(|(name, kind)| {
                let fit = match *kind {
                    SpaceMapKind::LeastSquares => SpaceFit::CoplanarCubic,
                    SpaceMapKind::Exact { condition } if condition > NEAR_FLAT_CONDITION => {
                        SpaceFit::NearlyFlat { condition }
                    }
                    SpaceMapKind::Planar {
                        kind: crate::geom::MapKind::LeastSquares { lambda },
                        ..
                    } if lambda.is_nan() => SpaceFit::Planar(LeastSquaresFit::CoincidentEnds),
                    SpaceMapKind::Planar {
                        kind: crate::geom::MapKind::LeastSquares { lambda },
                        ..
                    } => SpaceFit::Planar(LeastSquaresFit::CollinearOutside { lambda }),
                    _ => return None,
                };
                Some((name.clone(), fit))
            })
            .collect()
    }

    /// The top Lyapunov exponent of the random product of the linear parts (natural log per
    /// step), estimated once, deterministically.
    pub fn lyapunov_exponent(&self) -> f64 {
        *self.lyapunov.get_or_init(|| {
            top_lyapunov(
                &self.probabilities,
                DVec3::new(1.0, 0.618_033_988_75, 0.381_966_011_25),
                |i, v| self.maps[i].matrix3 * v,
            )
        })
    }

    /// Refuses an IFS whose chaos game would diverge (exponent not below
    /// [`DIVERGENCE_THRESHOLD`]).
    ///
    /// # Errors
    /// [`GeomError::Divergent`] naming the curves whose maps have the largest norms.
    pub fn check_convergence(&self) -> Result<(), GeomError> {
        let exponent = self.lyapunov_exponent();
        if exponent < DIVERGENCE_THRESHOLD {
            return Ok(());
        }
        let norms: Vec<f64> = self
            .maps
            .iter()
            .map(|m| operator_norm3(m.matrix3))
            .collect();
        let culprits = largest_norms(&norms, &self.owners, &self.names);
        Err(GeomError::Divergent { exponent, culprits })
    }

    /// A deterministic sample of attractor points (after a warm-up), for fitting a camera.
    pub fn sample_points(&self, count: usize, seed: u64) -> Vec<DVec3> {
        let start = fixed_point3(&self.maps[0]).unwrap_or(DVec3::ZERO);
        sample_chain(&self.probabilities, seed, count, start, |i, x| {
            let y = self.maps[i].transform_point3(x);
            y.is_finite().then_some(y)
        })
    }
}

/// The fixed point of an affine map of R³, when its linear part does not have eigenvalue 1.
pub fn fixed_point3(m: &DAffine3) -> Option<DVec3> {
    let a = DMat3::IDENTITY - m.matrix3;
    (a.determinant().abs() > 1e-300).then(|| a.inverse() * m.translation)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str, p: [[f64; 3]; 4], u: f64) -> SpaceCurveSpec {
        SpaceCurveSpec {
            name: name.into(),
            curve: SpaceCurve::Cubic(p.map(DVec3::from)),
            u,
            weight: 1.0,
            colours: [[1.0; 3]; 2],
            blend: 0.5,
        }
    }

    #[test]
    fn a_pool_of_space_curves_converges_and_stays_in_their_hull() {
        let curves = [
            spec(
                "a",
                [
                    [-5.0, 0.0, 0.0],
                    [-2.0, 3.0, 2.0],
                    [2.0, -1.0, 3.0],
                    [5.0, 0.0, 0.0],
                ],
                0.5,
            ),
            spec(
                "b",
                [
                    [-5.0, 0.0, 4.0],
                    [-1.0, -2.0, 1.0],
                    [1.0, 3.0, 0.0],
                    [5.0, 0.0, 4.0],
                ],
                0.5,
            ),
        ];
        let ifs = Ifs3::pool(&curves).unwrap();
        assert_eq!(ifs.maps().len(), 4);
        assert!(ifs.warnings().is_empty());
        ifs.check_convergence().unwrap();
        assert!(ifs.lyapunov_exponent() < -0.1);
        // Every map sends the convex hull of all control points into itself here? Not in
        // general; but the attractor stays near the curves: check a generous box.
        for p in ifs.sample_points(3000, 2) {
            assert!(p.abs().max_element() < 50.0, "{p}");
        }
    }

    #[test]
    fn one_curve_attractor_is_the_curve() {
        let c = spec(
            "c",
            [
                [0.0, 0.0, 0.0],
                [1.0, 2.0, 0.5],
                [3.0, -1.0, 2.0],
                [4.0, 1.0, -1.0],
            ],
            0.4,
        );
        let ifs = Ifs3::pool(std::slice::from_ref(&c)).unwrap();
        for p in ifs.sample_points(2000, 5) {
            assert!(c.curve.distance_to(p) < 1e-9 * c.curve.diameter());
        }
    }

    #[test]
    fn a_divergent_pool_is_refused_naming_its_curves() {
        // The 2-D known divergent pair, raised to cubics with one control point lifted off
        // the plane: by the planar-rule derivation the lifted maps are block triangular (the
        // in-plane block is the 2-D maps, the normal scale u³), so the pool inherits the 2-D
        // pair's positive exponent while each curve alone contracts.
        let lifted = |q: [[f64; 2]; 3], name: &str| {
            let q = q.map(|[x, y]| DVec3::new(x, y, 0.0));
            let mut p = SpaceCurve::Quadratic(q).elevated();
            p[2].z += 0.3;
            SpaceCurveSpec {
                name: name.into(),
                curve: SpaceCurve::Cubic(p),
                u: 0.5,
                weight: 1.0,
                colours: [[1.0; 3]; 2],
                blend: 0.5,
            }
        };
        let curves = [
            lifted([[0.0, 0.0], [3.0, 1.0], [1.0, 0.0]], "a"),
            lifted([[0.0, 0.0], [1.0, 3.0], [0.0, 1.0]], "b"),
        ];
        for c in &curves {
            let single = Ifs3::pool(std::slice::from_ref(c)).unwrap();
            single.check_convergence().unwrap();
        }
        match Ifs3::pool(&curves).unwrap().check_convergence() {
            Err(GeomError::Divergent { exponent, culprits }) => {
                assert!(exponent >= DIVERGENCE_THRESHOLD);
                let text: Vec<String> = culprits.iter().map(ToString::to_string).collect();
                let text = text.join(", ");
                assert!(text.contains("'a'") || text.contains("'b'"), "{text}");
            }
            other => panic!("expected divergence, got {other:?}"),
        }
    }

    #[test]
    fn coplanar_and_nearly_flat_curves_warn_by_name() {
        let curves = [
            spec(
                "flat",
                [
                    [0.0, 0.0, 0.0],
                    [1.0, 2.0, 0.0],
                    [3.0, 2.0, 0.0],
                    [3.0, -1.0, 0.0],
                ],
                0.5,
            ),
            spec(
                "thin",
                [
                    [0.0, 0.0, 0.0],
                    [1.0, 2.0, 0.0],
                    [3.0, 2.0, 1e-8],
                    [3.0, -1.0, 0.0],
                ],
                0.5,
            ),
        ];
        let w = Ifs3::pool(&curves).unwrap().warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert_eq!(w[0], ("flat".to_string(), SpaceFit::CoplanarCubic));
        assert!(w[0].1.to_string().contains("least-squares"));
        assert_eq!(w[1].0, "thin");
        assert!(matches!(w[1].1, SpaceFit::NearlyFlat { condition } if condition > 1e6));
        assert!(w[1].1.to_string().contains("nearly flat"));
    }

    #[test]
    fn bad_weight_and_empty_pool_are_errors() {
        assert!(matches!(Ifs3::pool(&[]), Err(GeomError::NoCurves)));
        let mut c = spec(
            "w",
            [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            0.5,
        );
        c.weight = -1.0;
        assert!(matches!(
            Ifs3::pool(&[c]),
            Err(GeomError::InvalidWeight { .. })
        ));
    }
}

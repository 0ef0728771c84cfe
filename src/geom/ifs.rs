//! Pooled iterated function systems: the maps of several curves joined into one IFS, with
//! selection probabilities and a convergence check.
//!
//! The paper gives no selection probabilities; nimbus picks every map with equal probability by
//! default, and a curve's relative `weight` scales the probability of both of its maps.

use glam::{DAffine2, DMat2, DVec2};

use super::{ColourMap, CurveMaps, GeomError, Linear, MapKind, QuadBezier, qbcifs_maps};

/// One curve's contribution to a pooled IFS.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSpec {
    /// The curve's name, used in warnings and errors.
    pub name: String,
    /// The control polygon.
    pub curve: QuadBezier,
    /// The split parameter, 0 < u < 1.
    pub u: f64,
    /// Relative selection weight of the curve's two maps (> 0).
    pub weight: f64,
    /// The colours of w1 and w2 (linear light); equal when the curve has one colour.
    pub colours: [Linear; 2],
    /// The blend s in (0, 1] of both maps' colour parts.
    pub blend: f64,
}

impl CurveSpec {
    /// A curve with weight 1 whose maps both carry `colour` with blend 0.5 (the scene default).
    pub fn new(name: impl Into<String>, curve: QuadBezier, u: f64, colour: Linear) -> Self {
        Self {
            name: name.into(),
            curve,
            u,
            weight: 1.0,
            colours: [colour; 2],
            blend: 0.5,
        }
    }
}

/// Why a curve's maps are a least-squares fit whose attractor is not the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeastSquaresFit {
    /// P0 and P2 coincide, so no affine map splits the curve exactly.
    CoincidentEnds,
    /// The control points are collinear with P1 outside the segment P0P2, at
    /// P1 = P0 + lambda (P2 - P0).
    CollinearOutside {
        /// Where P1 lies along P0P2.
        lambda: f64,
    },
}

impl std::fmt::Display for LeastSquaresFit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LeastSquaresFit::CoincidentEnds => f.write_str(
                "P0 and P2 coincide, so no affine map splits it exactly; using a least-squares \
                 fit whose attractor is not the curve",
            ),
            LeastSquaresFit::CollinearOutside { lambda } => write!(
                f,
                "control points are collinear with P1 outside the segment P0P2 \
                 (P1 = P0 + {lambda:.3} (P2 - P0)); using a least-squares fit whose attractor \
                 is not the curve"
            ),
        }
    }
}

/// A pooled IFS: affine maps with selection probabilities, each remembering its curve.
#[derive(Debug, Clone)]
pub struct Ifs {
    maps: Vec<DAffine2>,
    colour_maps: Vec<ColourMap>,
    probabilities: Vec<f64>,
    owners: Vec<usize>,
    names: Vec<String>,
    kinds: Vec<MapKind>,
    /// The Lyapunov estimate, computed once (the convergence check and the warm-up use it).
    lyapunov: std::sync::OnceLock<f64>,
}

impl PartialEq for Ifs {
    fn eq(&self, other: &Self) -> bool {
        (
            &self.maps,
            &self.colour_maps,
            &self.probabilities,
            &self.owners,
            &self.names,
            &self.kinds,
        ) == (
            &other.maps,
            &other.colour_maps,
            &other.probabilities,
            &other.owners,
            &other.names,
            &other.kinds,
        )
    }
}

/// The top Lyapunov exponent above which a pooled IFS counts as divergent. A random product of
/// the linear parts must shrink vectors on average by at least 0.1 % per step; slower contraction
/// gives a chaos game whose points wander far and converge too slowly to draw.
pub const DIVERGENCE_THRESHOLD: f64 = -1e-3;

impl Ifs {
    /// Pools the QBCIFS maps of `curves`; each curve's two maps share its weight equally.
    ///
    /// # Errors
    /// [`GeomError::NoCurves`] for an empty list, [`GeomError::InvalidWeight`] for a weight that
    /// is not positive and finite, and the errors of [`qbcifs_maps`] named after the curve.
    pub fn pool(curves: &[CurveSpec]) -> Result<Ifs, GeomError> {
        if curves.is_empty() {
            return Err(GeomError::NoCurves);
        }
        let total: f64 = curves.iter().map(|c| c.weight).sum();
        let mut ifs = Ifs {
            maps: Vec::with_capacity(2 * curves.len()),
            colour_maps: Vec::with_capacity(2 * curves.len()),
            probabilities: Vec::with_capacity(2 * curves.len()),
            owners: Vec::with_capacity(2 * curves.len()),
            names: Vec::with_capacity(curves.len()),
            kinds: Vec::with_capacity(curves.len()),
            lyapunov: std::sync::OnceLock::new(),
        };
        for (i, spec) in curves.iter().enumerate() {
            check_curve_style(&spec.name, spec.weight, spec.blend, &spec.colours)?;
            let CurveMaps { w1, w2, kind } =
                qbcifs_maps(&spec.curve, spec.u).map_err(|e| GeomError::Curve {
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

    /// The maps, two per curve in curve order (w1 then w2).
    pub fn maps(&self) -> &[DAffine2] {
        &self.maps
    }

    /// The colour part of each map, in the order of [`Ifs::maps`].
    pub fn colour_maps(&self) -> &[ColourMap] {
        &self.colour_maps
    }

    /// Whether every map carries the same colour: then every point of the attractor has that
    /// colour whatever the blends, and a renderer need not track colour at all.
    pub fn is_monochrome(&self) -> bool {
        is_monochrome(&self.colour_maps)
    }

    /// The smallest blend of any map (it sets how long a walker's colour takes to settle).
    pub fn min_blend(&self) -> f64 {
        min_blend(&self.colour_maps)
    }

    /// The selection probability of each map; they sum to 1.
    pub fn probabilities(&self) -> &[f64] {
        &self.probabilities
    }

    /// Whether every map has the same probability (the renderer then skips the alias table).
    pub fn is_uniform(&self) -> bool {
        is_uniform(&self.probabilities)
    }

    /// How each curve's maps were obtained, in curve order.
    pub fn kinds(&self) -> &[MapKind] {
        &self.kinds
    }

    /// The curve names, in curve order.
    pub fn curve_names(&self) -> &[String] {
        &self.names
    }

    /// The curves whose maps do not have the curve as attractor (least-squares fits), with
    /// why.
    pub fn warnings(&self) -> Vec<(String, LeastSquaresFit)> {
        self.names
            .iter()
            .zip(&self.kinds)
            .filter_map(|(name, kind)| match kind {
                MapKind::LeastSquares { lambda } if lambda.is_nan() => {
                    Some((name.clone(), LeastSquaresFit::CoincidentEnds))
                }
                MapKind::LeastSquares { lambda } => Some((
                    name.clone(),
                    LeastSquaresFit::CollinearOutside { lambda: *lambda },
                )),
                _ => None,
            })
            .collect()
    }

    /// Estimates the top Lyapunov exponent of the random product of the linear parts, chosen with
    /// the selection probabilities (natural log per step). Negative means the chaos game
    /// contracts on average. Deterministic: it uses a fixed internal random stream.
    pub fn lyapunov_exponent(&self) -> f64 {
        *self.lyapunov.get_or_init(|| self.estimate_lyapunov())
    }

    fn estimate_lyapunov(&self) -> f64 {
        top_lyapunov(
            &self.probabilities,
            DVec2::new(1.0, 0.618_033_988_75),
            |i, v| self.maps[i].matrix2 * v,
        )
    }

    /// Refuses an IFS whose chaos game would diverge.
    ///
    /// # Errors
    /// [`GeomError::Divergent`] naming the curves whose maps have the largest norms.
    pub fn check_convergence(&self) -> Result<(), GeomError> {
        // Every map contracting: the exponent is at most the log of the largest norm, so the
        // estimate (thousands of matrix products) is needed only when some map expands.
        let largest = self
            .maps
            .iter()
            .map(|m| operator_norm(m.matrix2))
            .fold(0.0, f64::max);
        if largest.ln() < DIVERGENCE_THRESHOLD {
            return Ok(());
        }
        let exponent = self.lyapunov_exponent();
        if exponent < DIVERGENCE_THRESHOLD {
            return Ok(());
        }
        let norms: Vec<f64> = self.maps.iter().map(|m| operator_norm(m.matrix2)).collect();
        let culprits = largest_norms(&norms, &self.owners, &self.names);
        Err(GeomError::Divergent { exponent, culprits })
    }

    /// A deterministic sample of attractor points (after a warm-up), for fitting a view window.
    pub fn sample_points(&self, count: usize, seed: u64) -> Vec<DVec2> {
        // Start on the attractor: the fixed point of a map lies on it.
        let start = fixed_point(&self.maps[0]).unwrap_or(DVec2::ZERO);
        sample_chain(&self.probabilities, seed, count, start, |i, x| {
            let y = self.maps[i].transform_point2(x);
            if y.is_finite() { Some(y) } else { None }
        })
    }
}

/// The fixed point of an affine map, when its linear part does not have eigenvalue 1.
pub fn fixed_point(m: &DAffine2) -> Option<DVec2> {
    let a = DMat2::IDENTITY - m.matrix2;
    (a.determinant().abs() > 1e-300).then(|| a.inverse() * m.translation)
}

/// The largest singular value of a 2x2 matrix.
pub fn operator_norm(m: DMat2) -> f64 {
    let ata = m.transpose() * m;
    let (a, b, d) = (ata.x_axis.x, ata.y_axis.x, ata.y_axis.y);
    let mean = 0.5 * (a + d);
    let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    (mean + radius).sqrt()
}

/// A tangent vector the Lyapunov estimate renormalises after every step.
pub(crate) trait Tangent: Copy {
    /// Euclidean length.
    fn norm(self) -> f64;
    /// The vector times `s`.
    fn scaled(self, s: f64) -> Self;
}

impl Tangent for DVec2 {
    fn norm(self) -> f64 {
        self.length()
    }
    fn scaled(self, s: f64) -> Self {
        self * s
    }
}

impl Tangent for glam::DVec3 {
    fn norm(self) -> f64 {
        self.length()
    }
    fn scaled(self, s: f64) -> Self {
        self * s
    }
}

/// Checks a curve's weight (finite, positive), blend (in (0, 1]) and colours (in [0, 1]): the
/// same rules for the 2-D and the 3-D pools.
pub(crate) fn check_curve_style(
    name: &str,
    weight: f64,
    blend: f64,
    colours: &[Linear; 2],
) -> Result<(), GeomError> {
    if !(weight.is_finite() && weight > 0.0) {
        return Err(GeomError::InvalidWeight {
            curve: name.to_string(),
            weight,
        });
    }
    let colours_ok = colours.iter().flatten().all(|c| (0.0..=1.0).contains(c));
    if !(blend > 0.0 && blend <= 1.0 && colours_ok) {
        return Err(GeomError::InvalidColour {
            curve: name.to_string(),
        });
    }
    Ok(())
}

/// Whether every colour map carries the same colour.
/// Whether every probability equals the first (within 1e-15): the chaos game then picks maps
/// by one multiply instead of an alias table. True for an empty list.
pub fn is_uniform(probabilities: &[f64]) -> bool {
    probabilities
        .first()
        .is_none_or(|&p0| probabilities.iter().all(|&p| (p - p0).abs() <= 1e-15))
}

pub(crate) fn is_monochrome(colour_maps: &[ColourMap]) -> bool {
    let c0 = colour_maps[0].colour;
    colour_maps.iter().all(|m| m.colour == c0)
}

/// The smallest blend of any colour map.
pub(crate) fn min_blend(colour_maps: &[ColourMap]) -> f64 {
    colour_maps.iter().map(|m| m.blend).fold(1.0, f64::min)
}

/// The top Lyapunov exponent of the random product of linear parts (`apply(i, v)` multiplies `v`
/// by map i's), maps chosen with `probabilities`: 4 runs of 3000 steps after 100 of warm-up, from
/// a fixed internal random stream, so the estimate is deterministic.
pub(crate) fn top_lyapunov<V: Tangent>(
    probabilities: &[f64],
    start: V,
    apply: impl Fn(usize, V) -> V,
) -> f64 {
    const RUNS: u64 = 4;
    const STEPS: usize = 3000;
    const WARMUP: usize = 100;
    let cumulative = cumulative(probabilities);
    let mut sum = 0.0;
    for run in 0..RUNS {
        let mut state = 0x5eed_0000_0000_0000 ^ run;
        let mut v = start.scaled(1.0 / start.norm());
        let mut acc = 0.0;
        for step in 0..WARMUP + STEPS {
            let r = splitmix(&mut state);
            v = apply(pick(&cumulative, r), v);
            let len = v.norm();
            if !(len.is_finite() && len > 0.0) {
                // A singular or overflowing product: treat as divergent only when it
                // overflowed; a singular map contracts everything.
                return if len == 0.0 {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                };
            }
            if step >= WARMUP {
                acc += libm::log(len);
            }
            v = v.scaled(1.0 / len);
        }
        sum += acc / STEPS as f64;
    }
    sum / RUNS as f64
}

/// The three maps with the largest norms, largest first; maps come two per curve (`owners`
/// gives each map's curve).
pub(crate) fn largest_norms(
    norms: &[f64],
    owners: &[usize],
    names: &[String],
) -> Vec<super::Culprit> {
    let mut order: Vec<(usize, f64)> = norms.iter().copied().enumerate().collect();
    order.sort_by(|a, b| b.1.total_cmp(&a.1));
    order
        .iter()
        .take(3)
        .map(|&(i, norm)| super::Culprit {
            curve: owners[i],
            name: names[owners[i]].clone(),
            map: if i % 2 == 0 { 1 } else { 2 },
            norm,
        })
        .collect()
}

/// `count` points of the chain x -> step(i, x) after 64 discarded steps, maps chosen with
/// `probabilities` from `seed`; a step returning `None` (a non-finite point) restarts at `start`.
pub(crate) fn sample_chain<V: Copy>(
    probabilities: &[f64],
    seed: u64,
    count: usize,
    start: V,
    step: impl Fn(usize, V) -> Option<V>,
) -> Vec<V> {
    let cumulative = cumulative(probabilities);
    let mut state = seed ^ 0xa11_5a3b_1e00;
    let mut x = start;
    let mut out = Vec::with_capacity(count);
    for i in 0..count + 64 {
        let r = splitmix(&mut state);
        match step(pick(&cumulative, r), x) {
            Some(y) => x = y,
            None => {
                x = start;
                continue;
            }
        }
        if i >= 64 {
            out.push(x);
        }
    }
    out
}

fn cumulative(p: &[f64]) -> Vec<f64> {
    let mut acc = 0.0;
    p.iter()
        .map(|&x| {
            acc += x;
            acc
        })
        .collect()
}

fn pick(cumulative: &[f64], r: u64) -> usize {
    let x = (r >> 11) as f64 / (1u64 << 53) as f64 * cumulative[cumulative.len() - 1];
    cumulative
        .partition_point(|&c| c <= x)
        .min(cumulative.len() - 1)
}

/// splitmix64: a small, well-mixed generator for the control-path samples (not the renderer).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str, pts: [(f64, f64); 3], u: f64) -> CurveSpec {
        let [a, b, c] = pts.map(|(x, y)| DVec2::new(x, y));
        CurveSpec::new(name, QuadBezier::new(a, b, c), u, [1.0; 3])
    }

    fn stratus_final() -> Vec<CurveSpec> {
        vec![
            spec("top", [(-10.0, 0.0), (0.0, 1.0), (10.0, 0.0)], 0.5),
            spec("bottom", [(-10.0, -3.0), (0.0, -4.0), (10.0, -3.0)], 0.5),
            spec("fall", [(-10.0, 0.0), (0.0, -1.5), (10.0, -3.0)], 0.5),
            spec("rise", [(-10.0, -3.0), (0.0, -1.5), (10.0, 0.0)], 0.5),
        ]
    }

    #[test]
    fn stratus_pools_eight_maps_and_converges() {
        let ifs = Ifs::pool(&stratus_final()).unwrap();
        assert_eq!(ifs.maps().len(), 8);
        assert!(ifs.is_uniform());
        assert!((ifs.probabilities().iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(ifs.kinds()[2], MapKind::MidpointCollinear);
        assert!(ifs.warnings().is_empty());
        let lyap = ifs.lyapunov_exponent();
        assert!(lyap < -0.1, "stratus exponent {lyap}");
        ifs.check_convergence().unwrap();
    }

    #[test]
    fn known_divergent_pair_is_refused_with_names() {
        let curves = vec![
            spec("a", [(0.0, 0.0), (3.0, 1.0), (1.0, 0.0)], 0.5),
            spec("b", [(0.0, 0.0), (1.0, 3.0), (0.0, 1.0)], 0.5),
        ];
        let ifs = Ifs::pool(&curves).unwrap();
        // Each curve alone converges: its maps have eigenvalues 1/2 and 1/4.
        for c in &curves {
            Ifs::pool(std::slice::from_ref(c))
                .unwrap()
                .check_convergence()
                .unwrap();
        }
        match ifs.check_convergence() {
            Err(GeomError::Divergent { exponent, culprits }) => {
                assert!(exponent > 0.0);
                let text: Vec<String> = culprits.iter().map(ToString::to_string).collect();
                let text = text.join(", ");
                assert!(text.contains("'a'") || text.contains("'b'"));
            }
            other => panic!("expected divergence, got {other:?}"),
        }
    }

    #[test]
    fn weights_scale_probabilities() {
        let mut curves = stratus_final();
        curves[0].weight = 3.0;
        let ifs = Ifs::pool(&curves).unwrap();
        assert!(!ifs.is_uniform());
        assert!((ifs.probabilities()[0] - 0.25).abs() < 1e-12);
        assert!((ifs.probabilities()[2] - 1.0 / 12.0).abs() < 1e-12);
        curves[1].weight = 0.0;
        assert!(matches!(
            Ifs::pool(&curves),
            Err(GeomError::InvalidWeight { .. })
        ));
    }

    #[test]
    fn empty_pool_and_bad_curve_are_errors() {
        assert!(matches!(Ifs::pool(&[]), Err(GeomError::NoCurves)));
        let bad = vec![spec("x", [(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)], 1.0)];
        let err = Ifs::pool(&bad).unwrap_err();
        assert!(err.to_string().contains("'x'"));
    }

    #[test]
    fn least_squares_curves_warn_by_name() {
        let curves = vec![spec("odd", [(0.0, 0.0), (6.0, 0.0), (4.0, 0.0)], 0.5)];
        let w = Ifs::pool(&curves).unwrap().warnings();
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].0, "odd");
        assert!(matches!(w[0].1, LeastSquaresFit::CollinearOutside { lambda } if lambda > 1.0));
    }

    #[test]
    fn sampled_points_lie_in_the_stratus_box() {
        let ifs = Ifs::pool(&stratus_final()).unwrap();
        for q in ifs.sample_points(2000, 1) {
            assert!(q.x.abs() <= 10.0 + 1e-9 && q.y >= -4.0 - 1e-9 && q.y <= 1.0 + 1e-9);
        }
    }

    #[test]
    fn operator_norm_of_shear_exceeds_one() {
        let m = DMat2::from_cols(DVec2::new(0.5, 0.0), DVec2::new(2.0, 0.25));
        assert!(operator_norm(m) > 1.0);
        assert!((operator_norm(DMat2::from_diagonal(DVec2::new(0.3, -0.7))) - 0.7).abs() < 1e-12);
    }
}

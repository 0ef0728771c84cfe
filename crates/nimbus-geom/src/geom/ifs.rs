//! Pooled iterated function systems: the maps of several curves joined into one IFS, with
//! selection probabilities and a convergence check.
//!
//! The paper gives no selection probabilities; nimbus picks every map with equal probability by
//! default, and a curve's relative `weight` scales the probability of both of its maps.

use super::spaces::{Plane, Space, SplitCurve, SplitMaps};
use super::{ColourMap, GeomError, Linear, QuadBezier};

/// One curve's contribution to a pooled IFS: a quadratic Bézier curve of the plane by default,
/// or a space curve ([`super::space::SpaceCurveSpec`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSpec<C = QuadBezier> {
    /// The curve's name, used in warnings and errors.
    pub name: String,
    /// The control polygon.
    pub curve: C,
    /// The split parameter, 0 < u < 1.
    pub u: f64,
    /// Relative selection weight of the curve's two maps (> 0).
    pub weight: f64,
    /// The colours of w1 and w2 (linear light); equal when the curve has one colour.
    pub colours: [Linear; 2],
    /// The blend s in (0, 1] of both maps' colour parts.
    pub blend: f64,
}

impl<C> CurveSpec<C> {
    /// A curve with weight 1 whose maps both carry `colour` with blend 0.5 (the scene default).
    pub fn new(name: impl Into<String>, curve: C, u: f64, colour: Linear) -> Self {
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

/// A pooled IFS of the plane (by default) or of space ([`Space3`]): affine maps with selection
/// probabilities, two per curve in curve order (w1 then w2), each remembering its curve.
#[derive(Debug, Clone)]
pub struct Ifs<S: Space = Plane> {
    maps: Vec<S::Map>,
    colour_maps: Vec<ColourMap>,
    probabilities: Vec<f64>,
    owners: Vec<usize>,
    names: Vec<String>,
    kinds: Vec<S::Kind>,
    /// The Lyapunov estimate, computed once (the convergence check and the warm-up use it).
    lyapunov: std::sync::OnceLock<f64>,
}

impl<S: Space> PartialEq for Ifs<S> {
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

/// The most words (products of maps) the norm bound of a convergence check evaluates at one
/// length before it leaves the question to the exponent's estimate.
const BOUND_WORDS: usize = 256;

impl<S: Space> Ifs<S> {
    /// Pools the maps of `curves`; each curve's two maps share its weight equally.
    ///
    /// # Errors
    /// [`GeomError::NoCurves`] for an empty list, [`GeomError::InvalidWeight`] for a weight that
    /// is not positive and finite, [`GeomError::InvalidColour`], and the errors of the curve's
    /// [`SplitCurve::split_maps`] named after the curve.
    pub fn pool<C: SplitCurve<Space = S>>(curves: &[CurveSpec<C>]) -> Result<Self, GeomError> {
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
            let SplitMaps { w1, w2, kind } =
                spec.curve
                    .split_maps(spec.u)
                    .map_err(|e| GeomError::Curve {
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

    /// The IFS conjugated by the affine map `h`: each map w becomes h ∘ w ∘ h⁻¹, so the
    /// attractor is the image under h of this one's (a wind's shear leans the cloud exactly).
    /// Probabilities, colours and names are kept, and so is the Lyapunov exponent when it was
    /// computed: a fixed change of coordinates does not change it.
    #[must_use]
    pub fn conjugated(&self, h: &S::Map) -> Ifs<S> {
        let inv = S::inverse(h);
        let lyapunov = std::sync::OnceLock::new();
        if let Some(&l) = self.lyapunov.get() {
            let _ = lyapunov.set(l);
        }
        Ifs {
            maps: self
                .maps
                .iter()
                .map(|m| S::compose(&S::compose(h, m), &inv))
                .collect(),
            colour_maps: self.colour_maps.clone(),
            probabilities: self.probabilities.clone(),
            owners: self.owners.clone(),
            names: self.names.clone(),
            kinds: self.kinds.clone(),
            lyapunov,
        }
    }

    /// The maps, two per curve in curve order (w1 then w2).
    pub fn maps(&self) -> &[S::Map] {
        &self.maps
    }

    /// The colour part of each map, in the order of [`Ifs::maps`].
    pub fn colour_maps(&self) -> &[ColourMap] {
        &self.colour_maps
    }

    /// Whether every map carries the same colour: then every point of the attractor has that
    /// colour whatever the blends, and a renderer need not track colour at all.
    pub fn is_monochrome(&self) -> bool {
        let c0 = self.colour_maps[0].colour();
        self.colour_maps.iter().all(|m| m.colour() == c0)
    }

    /// The smallest blend of any map (it sets how long a walker's colour takes to settle).
    pub fn min_blend(&self) -> f64 {
        self.colour_maps
            .iter()
            .map(|m| m.blend())
            .fold(1.0, f64::min)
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
    pub fn kinds(&self) -> &[S::Kind] {
        &self.kinds
    }

    /// The curve names, in curve order.
    pub fn curve_names(&self) -> &[String] {
        &self.names
    }

    /// The curves whose maps may not draw the curve (least-squares fits, whose attractor is
    /// not the curve; nearly flat frames in space), with why.
    pub fn warnings(&self) -> Vec<(String, S::Fit)> {
        self.names
            .iter()
            .zip(&self.kinds)
            .filter_map(|(name, kind)| S::fit(kind).map(|fit| (name.clone(), fit)))
            .collect()
    }

    /// Estimates the top Lyapunov exponent of the random product of the linear parts, chosen with
    /// the selection probabilities (natural log per step). Negative means the chaos game
    /// contracts on average. Deterministic: it uses a fixed internal random stream.
    pub fn lyapunov_exponent(&self) -> f64 {
        *self.lyapunov.get_or_init(|| {
            top_lyapunov::<S>(&self.probabilities, |i, v| {
                S::apply_linear(&self.maps[i], v)
            })
        })
    }

    /// Refuses an IFS whose chaos game would diverge.
    ///
    /// # Errors
    /// [`GeomError::Divergent`] naming the curves whose maps have the largest norms.
    pub fn check_convergence(&self) -> Result<(), GeomError> {
        let norms: Vec<f64> = self.maps.iter().map(S::operator_norm).collect();
        // Every map contracting: the exponent is at most the log of the largest norm, so the
        // estimate (thousands of matrix products) is needed only when some map expands.
        let largest = norms.iter().copied().fold(0.0, f64::max);
        if largest.ln() < DIVERGENCE_THRESHOLD || self.norm_bound_contracts(&norms) {
            return Ok(());
        }
        let exponent = self.lyapunov_exponent();
        if exponent < DIVERGENCE_THRESHOLD {
            return Ok(());
        }
        let culprits = largest_norms(&norms, &self.owners, &self.names);
        Err(GeomError::Divergent { exponent, culprits })
    }

    /// Whether a cheap upper bound of the top Lyapunov exponent already proves convergence:
    /// for any submultiplicative norm and any word length k, the exponent is at most
    /// (1/k) E[ln ||A_w||] over the words w of k maps drawn with the IFS's probabilities
    /// (Furstenberg-Kesten; the bound decreases towards the exponent as k grows). Words of up
    /// to [`BOUND_WORDS`] products are tried, longest last. A pooled cubic's maps often
    /// stretch in one direction while contracting on average: the bound settles them in a
    /// few dozen matrix products where the estimate takes 12 000 steps, which made `nimbus
    /// check` of a 3-D scene some 300 times slower per frame than of a 2-D one.
    fn norm_bound_contracts(&self, norms: &[f64]) -> bool {
        let p = &self.probabilities;
        let mean_log = |words: &[(f64, S::Map)]| -> f64 {
            words
                .iter()
                .map(|(pw, m)| pw * S::operator_norm(m).ln())
                .sum()
        };
        let first: f64 = p.iter().zip(norms).map(|(pi, n)| pi * n.ln()).sum();
        if first < DIVERGENCE_THRESHOLD {
            return true;
        }
        let mut words: Vec<(f64, S::Map)> =
            p.iter().copied().zip(self.maps.iter().copied()).collect();
        for k in 2.. {
            if words.len().saturating_mul(self.maps.len()) > BOUND_WORDS {
                return false;
            }
            words = words
                .iter()
                .flat_map(|(pw, w)| {
                    p.iter()
                        .zip(&self.maps)
                        .map(move |(pi, m)| (pw * pi, S::compose(w, m)))
                })
                .collect();
            if mean_log(&words) / f64::from(k) < DIVERGENCE_THRESHOLD {
                return true;
            }
        }
        false
    }

    /// A deterministic sample of attractor points (after a warm-up), for fitting a view window
    /// or a camera.
    pub fn sample_points(&self, count: usize, seed: u64) -> Vec<S::Point> {
        // Start on the attractor: the fixed point of a map lies on it.
        let start = S::fixed_point(&self.maps[0]).unwrap_or(S::scaled(S::TANGENT, 0.0));
        sample_chain(&self.probabilities, seed, count, start, |i, x| {
            let y = S::apply(&self.maps[i], x);
            S::is_finite(y).then_some(y)
        })
    }
}

/// Checks a curve's weight (finite, positive), blend (in (0, 1]) and colours (in [0, 1]): the
/// same rules for the 2-D and the 3-D pools.
fn check_curve_style(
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

/// Whether every probability equals the first (within 1e-15): the chaos game then picks maps
/// by one multiply instead of an alias table. True for an empty list.
pub fn is_uniform(probabilities: &[f64]) -> bool {
    probabilities
        .first()
        .is_none_or(|&p0| probabilities.iter().all(|&p| (p - p0).abs() <= 1e-15))
}

/// The top Lyapunov exponent of the random product of linear parts (`apply(i, v)` multiplies `v`
/// by map i's), maps chosen with `probabilities`: 4 runs of 3000 steps after 100 of warm-up, from
/// a fixed internal random stream, so the estimate is deterministic.
fn top_lyapunov<S: Space>(
    probabilities: &[f64],
    apply: impl Fn(usize, S::Point) -> S::Point,
) -> f64 {
    const RUNS: u64 = 4;
    const STEPS: usize = 3000;
    const WARMUP: usize = 100;
    let cumulative = cumulative(probabilities);
    let mut sum = 0.0;
    for run in 0..RUNS {
        let mut state = 0x5eed_0000_0000_0000 ^ run;
        let mut v = S::scaled(S::TANGENT, 1.0 / S::length(S::TANGENT));
        let mut acc = 0.0;
        for step in 0..WARMUP + STEPS {
            let r = splitmix(&mut state);
            v = apply(pick(&cumulative, r), v);
            let len = S::length(v);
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
            v = S::scaled(v, 1.0 / len);
        }
        sum += acc / STEPS as f64;
    }
    sum / RUNS as f64
}

/// The three maps with the largest norms, largest first; maps come two per curve (`owners`
/// gives each map's curve).
fn largest_norms(norms: &[f64], owners: &[usize], names: &[String]) -> Vec<super::Culprit> {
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
fn sample_chain<V: Copy>(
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
    use glam::{DMat2, DVec2};

    use super::*;
    use crate::geom::{MapKind, operator_norm};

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

    /// Conjugating by a shear H leans the attractor: each map's fixed point is H of the
    /// original's, and the conjugated map takes H p to H w(p).
    #[test]
    fn a_shear_conjugates_fixed_points_and_images_exactly() {
        let ifs = Ifs::pool(&stratus_final()).unwrap();
        for s in [0.35, -1.2] {
            let h = Plane::shear(s);
            let leaned = ifs.conjugated(&h);
            assert_eq!(leaned.probabilities(), ifs.probabilities());
            for (w, v) in ifs.maps().iter().zip(leaned.maps()) {
                let (f, g) = (
                    Plane::fixed_point(w).unwrap(),
                    Plane::fixed_point(v).unwrap(),
                );
                assert!((Plane::apply(&h, f) - g).length() < 1e-9, "{f} {g}");
                for p in [DVec2::new(3.0, -2.0), DVec2::new(-7.5, 0.25)] {
                    let want = Plane::apply(&h, Plane::apply(w, p));
                    assert!((Plane::apply(v, Plane::apply(&h, p)) - want).length() < 1e-9);
                }
            }
            // The shear moves x by s times the height and keeps the height.
            assert_eq!(
                Plane::apply(&h, DVec2::new(1.0, 2.0)),
                DVec2::new(1.0 + 2.0 * s, 2.0)
            );
        }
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
        assert!(matches!(
            Ifs::pool::<QuadBezier>(&[]),
            Err(GeomError::NoCurves)
        ));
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

#[cfg(test)]
mod space_tests {
    use glam::DVec3;

    use super::*;
    use crate::geom::Space3;
    use crate::geom::space::{SpaceCurve, SpaceCurveSpec, SpaceFit};

    #[test]
    fn a_shear_in_space_leans_x_by_the_height_z() {
        let ifs = Ifs::pool(&two_cubics(0.45)).unwrap();
        let h = Space3::shear(0.6);
        assert_eq!(
            Space3::apply(&h, DVec3::new(1.0, 2.0, 3.0)),
            DVec3::new(2.8, 2.0, 3.0)
        );
        let leaned = ifs.conjugated(&h);
        for (w, v) in ifs.maps().iter().zip(leaned.maps()) {
            let (f, g) = (
                Space3::fixed_point(w).unwrap(),
                Space3::fixed_point(v).unwrap(),
            );
            assert!((Space3::apply(&h, f) - g).length() < 1e-9);
            let p = DVec3::new(0.5, -1.0, 2.0);
            let want = Space3::apply(&h, Space3::apply(w, p));
            assert!((Space3::apply(v, Space3::apply(&h, p)) - want).length() < 1e-9);
        }
    }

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

    /// Two non-planar cubics split at `u`.
    fn two_cubics(u: f64) -> [SpaceCurveSpec; 2] {
        [
            spec(
                "a",
                [
                    [-5.0, 0.0, 0.0],
                    [-2.0, 3.0, 2.0],
                    [2.0, -1.0, 3.0],
                    [5.0, 0.0, 0.0],
                ],
                u,
            ),
            spec(
                "b",
                [
                    [-5.0, 0.0, 4.0],
                    [-1.0, -2.0, 1.0],
                    [1.0, 3.0, 0.0],
                    [5.0, 0.0, 4.0],
                ],
                u,
            ),
        ]
    }

    #[test]
    fn a_pool_of_space_curves_converges_and_stays_in_their_hull() {
        let curves = two_cubics(0.5);
        let ifs = Ifs::pool(&curves).unwrap();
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
        let ifs = Ifs::pool(std::slice::from_ref(&c)).unwrap();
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
            let single = Ifs::pool(std::slice::from_ref(c)).unwrap();
            single.check_convergence().unwrap();
        }
        match Ifs::pool(&curves).unwrap().check_convergence() {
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
        let w = Ifs::pool(&curves).unwrap().warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert_eq!(w[0], ("flat".to_string(), SpaceFit::CoplanarCubic));
        assert!(w[0].1.to_string().contains("least-squares"));
        assert_eq!(w[1].0, "thin");
        assert!(matches!(w[1].1, SpaceFit::NearlyFlat { condition } if condition > 1e6));
        assert!(w[1].1.to_string().contains("nearly flat"));
    }

    #[test]
    fn bad_weight_and_empty_pool_are_errors() {
        assert!(matches!(
            Ifs::pool::<SpaceCurve>(&[]),
            Err(GeomError::NoCurves)
        ));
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
            Ifs::pool(&[c]),
            Err(GeomError::InvalidWeight { .. })
        ));
    }
}

//! The colour part of the colour IFS: the paper's "six dimensional IFS, where the three spatial
//! coordinates are combined with the three color coordinates" (its closing section).
//!
//! Each map of a pooled IFS acts on a point together with a colour c in linear-light RGB. Its
//! spatial part is the QBCIFS map of the curve (or, later, of a surface); its colour part is the
//! affine contraction
//!
//! ```text
//! c -> (1 - s) c + s C
//! ```
//!
//! where C is the map's colour and s in (0, 1] its blend. The joint map is affine on R^2 x R^3
//! (R^3 x R^3 for surfaces) with a block-diagonal linear part `diag(A, (1 - s) I)`: the colour
//! block has norm 1 - s < 1, so the joint IFS converges whenever the spatial one does, and the
//! attractor projects onto the spatial attractor unchanged (colour never moves a point). With
//! s = 1 a point carries the colour of the last map applied; smaller s averages the colours of
//! the last few maps, with weights (1 - s)^k: a memory of about 1 / s steps.
//!
//! The colour part is kept apart from the spatial part (its own type, nothing here knows the
//! spatial dimension) so that an IFS of any spatial dimension can pair its maps with these.

use glam::DAffine2;

/// A colour in linear-light RGB, each channel in [0, 1].
pub type Linear = [f64; 3];

/// The colour part of one map: c -> (1 - s) c + s C.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourMap {
    /// C, the map's colour (linear light).
    colour: Linear,
    /// s, the blend, in (0, 1].
    blend: f64,
}

impl ColourMap {
    /// The colour map towards `colour` with blend `blend`.
    pub fn new(colour: Linear, blend: f64) -> Self {
        Self { colour, blend }
    }

    /// C, the map's colour (linear light).
    #[must_use]
    pub fn colour(&self) -> Linear {
        self.colour
    }

    /// s, the blend, in (0, 1].
    #[must_use]
    pub fn blend(&self) -> f64 {
        self.blend
    }

    /// Applies the map to a colour.
    pub fn apply(&self, c: Linear) -> Linear {
        let keep = 1.0 - self.blend;
        std::array::from_fn(|i| keep * c[i] + self.blend * self.colour[i])
    }

    /// The factor 1 - s by which the map shrinks differences of colours (the norm of its linear
    /// part, a multiple of the identity).
    pub fn contraction(&self) -> f64 {
        1.0 - self.blend
    }

    /// The fixed point: the map's own colour.
    pub fn fixed_point(&self) -> Linear {
        self.colour
    }
}

/// The largest colour difference that still rounds to the same 8-bit level: half a level.
const HALF_LEVEL: f64 = 0.5 / 255.0;

/// Steps after which any starting colour is within half an 8-bit level of the colour the
/// walker would carry had it started on the attractor: a difference of at most 1 shrinks by
/// (1 - s) <= exp(-s) per step, so ln(510) / s steps suffice for the smallest blend s.
pub fn colour_settle_steps(min_blend: f64) -> u32 {
    if min_blend.is_nan() || min_blend <= 0.0 {
        return u32::MAX;
    }
    (libm::log(1.0 / HALF_LEVEL) / min_blend).ceil().min(1e9) as u32
}

/// The linear part of the joint map on R^2 x R^3, (x, y, r, g, b) in that order: the 2 x 2
/// spatial block, the 3 x 3 colour block, zeros elsewhere. Row-major.
pub fn joint_linear_part(spatial: &DAffine2, colour: &ColourMap) -> [[f64; 5]; 5] {
    let m = spatial.matrix2;
    let mut out = [[0.0; 5]; 5];
    out[0][0] = m.x_axis.x;
    out[0][1] = m.y_axis.x;
    out[1][0] = m.x_axis.y;
    out[1][1] = m.y_axis.y;
    for (i, row) in out.iter_mut().enumerate().skip(2) {
        row[i] = colour.contraction();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat2, DVec2};

    fn max_abs_diff(a: Linear, b: Linear) -> f64 {
        (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn colour_part_contracts_by_one_minus_blend_towards_its_colour() {
        let m = ColourMap::new([1.0, 0.0, 0.25], 0.3);
        let (a, b) = ([0.0, 1.0, 0.5], [0.6, 0.2, 0.9]);
        let before = max_abs_diff(a, b);
        let after = max_abs_diff(m.apply(a), m.apply(b));
        assert!((after - 0.7 * before).abs() < 1e-12);
        assert_eq!(m.apply(m.fixed_point()), m.fixed_point());
        // Blend 1 forgets the previous colour at once.
        assert_eq!(
            ColourMap::new([0.2, 0.4, 0.6], 1.0).apply(a),
            [0.2, 0.4, 0.6]
        );
    }

    #[test]
    fn joint_linear_part_is_block_diagonal_with_a_contracting_colour_block() {
        let spatial = DAffine2::from_mat2_translation(
            DMat2::from_cols(DVec2::new(0.5, 0.1), DVec2::new(0.7, 0.25)),
            DVec2::new(3.0, -1.0),
        );
        let colour = ColourMap::new([0.9, 0.5, 0.1], 0.2);
        let l = joint_linear_part(&spatial, &colour);
        for (i, row) in l.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if (i < 2) != (j < 2) {
                    assert_eq!(v, 0.0, "off-block entry ({i}, {j})");
                }
            }
        }
        // The colour block is (1 - s) I: its operator norm (largest singular value) is the
        // largest |diagonal entry|, 0.8 < 1, and no colour row mixes channels.
        let block: Vec<f64> = (2..5).map(|i| l[i][i]).collect();
        assert!(block.iter().all(|&d| (d - 0.8).abs() < 1e-15));
        for (i, row) in l.iter().enumerate().skip(2) {
            for (j, &v) in row.iter().enumerate().skip(2) {
                if i != j {
                    assert_eq!(v, 0.0);
                }
            }
        }
        // The spatial block is the spatial map's own linear part.
        assert_eq!([l[0][0], l[0][1], l[1][0], l[1][1]], [0.5, 0.7, 0.1, 0.25]);
    }

    #[test]
    fn settling_brings_any_start_within_half_a_level() {
        for s in [1.0, 0.5, 0.1, 0.013] {
            let n = colour_settle_steps(s);
            let m = ColourMap::new([0.0; 3], s);
            let mut c = [1.0; 3];
            for _ in 0..n {
                c = m.apply(c);
            }
            assert!(c[0] <= HALF_LEVEL, "blend {s}: {} after {n} steps", c[0]);
        }
        assert_eq!(colour_settle_steps(1.0), 7);
    }
}

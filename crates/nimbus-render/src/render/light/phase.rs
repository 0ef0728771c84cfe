//! The phase function of cloud droplets: a mix of two Henyey–Greenstein lobes, one forward and
//! one backward, as real-time cloud renderers use (Schneider 2015, Hillaire 2016).

use std::f64::consts::PI;

/// Henyey–Greenstein: the probability density, per steradian, of scattering by an angle whose
/// cosine is `cos_theta`, for asymmetry `g` in (-1, 1) (its mean cosine). Uses only basic IEEE
/// operations (a square root, no `pow`), so it is the same on every machine.
pub fn henyey_greenstein(cos_theta: f64, g: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * cos_theta;
    (1.0 - g * g) / (4.0 * PI * d * d.sqrt())
}

/// Two lobes: `mix` of the forward lobe (asymmetry `forward` > 0) and `1 - mix` of the backward
/// one (`backward` < 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// Asymmetry of the forward lobe.
    pub forward: f64,
    /// Asymmetry of the backward lobe.
    pub backward: f64,
    /// Weight of the forward lobe, in [0, 1].
    pub mix: f64,
}

impl Phase {
    /// The density of scattering by an angle of cosine `cos_theta`, with both asymmetries scaled
    /// by `scale` (the multiple-scattering octaves flatten the lobes).
    pub fn eval(&self, cos_theta: f64, scale: f64) -> f64 {
        self.mix * henyey_greenstein(cos_theta, self.forward * scale)
            + (1.0 - self.mix) * henyey_greenstein(cos_theta, self.backward * scale)
    }

    /// The largest value over all angles (at 0 or 180 degrees, where the lobes peak).
    pub fn peak(&self) -> f64 {
        self.eval(1.0, 1.0).max(self.eval(-1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integral over the sphere of f(cos theta), by the midpoint rule in cos theta (the
    /// azimuth integrates to 2 pi).
    fn over_sphere(f: impl Fn(f64) -> f64) -> f64 {
        let n = 400_000;
        let h = 2.0 / f64::from(n);
        (0..n)
            .map(|i| f(-1.0 + (f64::from(i) + 0.5) * h) * h)
            .sum::<f64>()
            * 2.0
            * PI
    }

    #[test]
    fn each_lobe_integrates_to_one_with_mean_cosine_g() {
        for g in [-0.3, 0.0, 0.5, 0.8] {
            let total = over_sphere(|c| henyey_greenstein(c, g));
            let mean = over_sphere(|c| c * henyey_greenstein(c, g));
            assert!((total - 1.0).abs() < 1e-4, "g {g}: integral {total}");
            assert!((mean - g).abs() < 1e-4, "g {g}: mean cosine {mean}");
        }
    }

    #[test]
    fn the_mix_is_a_density_too_and_peaks_forward() {
        let p = Phase {
            forward: 0.8,
            backward: -0.3,
            mix: 0.7,
        };
        assert!((over_sphere(|c| p.eval(c, 1.0)) - 1.0).abs() < 1e-4);
        assert!((over_sphere(|c| p.eval(c, 0.25)) - 1.0).abs() < 1e-4);
        assert_eq!(p.peak(), p.eval(1.0, 1.0));
        assert!(p.eval(1.0, 1.0) > 10.0 * p.eval(0.0, 1.0));
        // Back-scatter: more light straight back than sideways.
        assert!(p.eval(-1.0, 1.0) > p.eval(0.0, 1.0));
    }
}

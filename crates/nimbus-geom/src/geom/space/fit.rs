//! Least-squares affine maps of R³: the fallback for control polygons that no affine map sends
//! exactly onto their sub-polygons (coplanar cubics that are not raised quadratics).

use glam::{DAffine3, DMat3, DVec3};

use super::sym3::{outer3, symmetric_pinv3};

/// The affine map minimising the squared error from `from` to `to` (paired points), with the
/// smallest linear part when the fit is not unique (the `from` points span less than R³): it
/// sends every direction normal to their span to zero.
pub fn fit_affine3(from: &[DVec3], to: &[DVec3]) -> DAffine3 {
    let n = from.len().min(to.len()).max(1) as f64;
    let mean_from = from.iter().copied().sum::<DVec3>() / n;
    let mean_to = to.iter().copied().sum::<DVec3>() / n;
    let mut xx = DMat3::ZERO;
    let mut yx = DMat3::ZERO;
    for (p, q) in from.iter().zip(to) {
        let x = *p - mean_from;
        xx += outer3(x, x);
        yx += outer3(*q - mean_to, x);
    }
    let m = yx * symmetric_pinv3(xx);
    DAffine3::from_mat3_translation(m, mean_to - m * mean_from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_data_is_fitted_exactly() {
        let w = DAffine3::from_mat3_translation(
            DMat3::from_cols(
                DVec3::new(0.5, 0.1, 0.0),
                DVec3::new(0.0, 0.3, 0.2),
                DVec3::new(0.1, 0.0, 0.4),
            ),
            DVec3::new(1.0, -2.0, 0.5),
        );
        let from = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE];
        let to: Vec<DVec3> = from.iter().map(|p| w.transform_point3(*p)).collect();
        let fit = fit_affine3(&from, &to);
        for p in from {
            assert!(fit.transform_point3(p).distance(w.transform_point3(p)) < 1e-12);
        }
    }

    #[test]
    fn planar_data_leaves_the_normal_out() {
        let from = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
        let to = from.map(|p| 0.5 * p);
        let fit = fit_affine3(&from, &to);
        assert!(fit.matrix3.mul_vec3(DVec3::Z).length() < 1e-12);
        assert!(
            fit.transform_point3(DVec3::new(0.3, 0.7, 0.0))
                .distance(DVec3::new(0.15, 0.35, 0.0))
                < 1e-12
        );
    }
}

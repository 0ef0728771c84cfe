//! Symmetric 3x3 matrices: eigen-decomposition by cyclic Jacobi rotations, and what the space
//! maps need from it (singular values, condition numbers, the pseudo-inverse of a Gram matrix).
//!
//! Jacobi is used rather than the closed-form cubic because it stays accurate for the nearly
//! singular Gram matrices of nearly flat control frames, which is exactly where the condition
//! number matters.

use glam::{DMat3, DVec3};

/// Eigenvalues (descending) and the matching unit eigenvectors of a symmetric matrix.
pub(super) fn symmetric_eigen(m: DMat3) -> ([f64; 3], [DVec3; 3]) {
    let mut a = m.to_cols_array_2d();
    let mut v = DMat3::IDENTITY.to_cols_array_2d();
    for _sweep in 0..32 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation angle that zeroes a[p][q] (Golub and Van Loan's stable form).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (row_p, row_q) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * row_p[k] - s * row_q[k];
                a[q][k] = s * row_p[k] + c * row_q[k];
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    // `v` holds columns as rows of the 2-D array transposed: column j is (v[0][j], v[1][j], v[2][j])
    // because we rotated the rows' entries; rebuild the eigenvectors accordingly.
    let vecs = [0, 1, 2].map(|j| DVec3::new(v[0][j], v[1][j], v[2][j]));
    let vals = [a[0][0], a[1][1], a[2][2]];
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
    (order.map(|i| vals[i]), order.map(|i| vecs[i]))
}

/// The singular values of `m`, largest first.
pub(super) fn singular_values(m: DMat3) -> [f64; 3] {
    symmetric_eigen(m.transpose() * m)
        .0
        .map(|l| l.max(0.0).sqrt())
}

/// The 2-norm condition number σ_max / σ_min (infinite for a singular matrix). σ_min is taken
/// as 1 / σ_max of the inverse: the smallest eigenvalue of the Gram matrix would square the
/// condition number and lose everything beyond about 1e8 to rounding.
pub fn condition_number(m: DMat3) -> f64 {
    let det = m.determinant();
    if det == 0.0 || !det.is_finite() {
        return f64::INFINITY;
    }
    let cond = operator_norm3(m) * operator_norm3(m.inverse());
    if cond.is_finite() {
        cond
    } else {
        f64::INFINITY
    }
}

/// The largest singular value.
pub fn operator_norm3(m: DMat3) -> f64 {
    singular_values(m)[0]
}

/// Pseudo-inverse of a symmetric positive semi-definite matrix: eigenvalues below `1e-12` of the
/// largest count as zero.
pub(super) fn symmetric_pinv3(m: DMat3) -> DMat3 {
    let (vals, vecs) = symmetric_eigen(m);
    let tol = 1e-12 * vals[0].abs().max(f64::MIN_POSITIVE);
    let mut inv = DMat3::ZERO;
    for (l, e) in vals.iter().zip(vecs) {
        if *l > tol {
            inv += outer3(e, e) * (1.0 / l);
        }
    }
    inv
}

/// The outer product x yᵀ.
pub(super) fn outer3(x: DVec3, y: DVec3) -> DMat3 {
    DMat3::from_cols(x * y.x, x * y.y, x * y.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_of_a_rotated_diagonal_matrix() {
        let r = DMat3::from_rotation_z(0.4) * DMat3::from_rotation_x(1.1);
        let m = r * DMat3::from_diagonal(DVec3::new(2.0, 7.0, -1.0)) * r.transpose();
        let (vals, vecs) = symmetric_eigen(m);
        for (got, want) in vals.iter().zip([7.0, 2.0, -1.0]) {
            assert!((got - want).abs() < 1e-12, "{vals:?}");
        }
        for (l, e) in vals.iter().zip(vecs) {
            assert!((m * e - *l * e).length() < 1e-12);
            assert!((e.length() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn condition_number_of_a_scaled_frame() {
        let m = DMat3::from_diagonal(DVec3::new(1.0, 1e-3, 10.0));
        assert!((condition_number(m) - 1e4).abs() < 1e-6);
        let flat = DMat3::from_cols(DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0));
        assert!(condition_number(flat) > 1e12);
        assert!(
            (operator_norm3(DMat3::from_diagonal(DVec3::new(0.3, -0.9, 0.5))) - 0.9).abs() < 1e-12
        );
    }

    #[test]
    fn pinv_inverts_on_the_range() {
        let m = outer3(DVec3::X, DVec3::X) * 4.0 + outer3(DVec3::Y, DVec3::Y);
        let p = symmetric_pinv3(m);
        assert!((p * DVec3::X - 0.25 * DVec3::X).length() < 1e-12);
        assert!((p * DVec3::Y - DVec3::Y).length() < 1e-12);
        assert!((p * DVec3::Z).length() < 1e-12);
    }
}

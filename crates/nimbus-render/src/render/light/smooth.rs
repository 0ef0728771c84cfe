//! A separable Gaussian blur of a voxel field: the chaos game's strands become soft billows.
//! Each pass is a 1-D convolution along one axis with zero outside the box; the weights come
//! from `libm` and every value is summed in the same order whatever the threads, so the blur is
//! the same bytes on any machine and thread count.

use rayon::prelude::*;

/// The normalised weights of a Gaussian of `sigma` cells, out to 3 sigma.
fn weights(sigma: f64) -> Vec<f32> {
    let r = (3.0 * sigma).ceil() as i64;
    let w: Vec<f64> = (-r..=r)
        .map(|m| libm::exp(-((m * m) as f64) / (2.0 * sigma * sigma)))
        .collect();
    let total: f64 = w.iter().sum();
    w.iter().map(|v| (v / total) as f32).collect()
}

/// Blurs `values` (cell `(k * ny + j) * nx + i`) by a Gaussian of `sigma` cells along x and y,
/// and z when the field has more than one layer; `sigma <= 0` leaves it as it is. Runs on the
/// current rayon pool.
pub(super) fn gaussian(values: &mut [f32], [nx, ny, nz]: [usize; 3], sigma: f64) {
    if sigma <= 0.0 || values.is_empty() {
        return;
    }
    let w = weights(sigma);
    let r = w.len() / 2;
    let mut tmp = vec![0f32; values.len()];
    // x: along each row.
    tmp.par_chunks_mut(nx)
        .zip(values.par_chunks(nx))
        .for_each(|(out, row)| convolve(row, 1, out, 1, nx, &w, r));
    // y: along each column of a slice, a whole row at a time (contiguous, vectorisable).
    values
        .par_chunks_mut(nx * ny)
        .zip(tmp.par_chunks(nx * ny))
        .for_each(|(out, slice)| rows_pass(slice, out, nx, ny, &w, r));
    if nz > 1 {
        // z: the slices as rows of a slab, for each row index j.
        let slice = nx * ny;
        tmp.par_chunks_mut(nx).enumerate().for_each(|(row, out)| {
            let (k, j) = (row / ny, row % ny);
            out.fill(0.0);
            for (m, &wm) in w.iter().enumerate() {
                let kk = k as i64 + m as i64 - r as i64;
                if kk < 0 || kk >= nz as i64 {
                    continue;
                }
                let src = &values[kk as usize * slice + j * nx..][..nx];
                for (o, &v) in out.iter_mut().zip(src) {
                    *o += wm * v;
                }
            }
        });
        values.copy_from_slice(&tmp);
    }
}

/// One 1-D convolution of `n` samples.
fn convolve(src: &[f32], ss: usize, out: &mut [f32], os: usize, n: usize, w: &[f32], r: usize) {
    for i in 0..n {
        let lo = i.saturating_sub(r);
        let hi = (i + r).min(n - 1);
        let mut acc = 0f32;
        for s in lo..=hi {
            acc += w[s + r - i] * src[s * ss];
        }
        out[i * os] = acc;
    }
}

/// The y pass over one slice: each output row is the weighted sum of whole input rows.
fn rows_pass(slice: &[f32], out: &mut [f32], nx: usize, ny: usize, w: &[f32], r: usize) {
    for j in 0..ny {
        let dst = &mut out[j * nx..][..nx];
        dst.fill(0.0);
        for (m, &wm) in w.iter().enumerate() {
            let jj = j as i64 + m as i64 - r as i64;
            if jj < 0 || jj >= ny as i64 {
                continue;
            }
            for (o, &v) in dst.iter_mut().zip(&slice[jj as usize * nx..][..nx]) {
                *o += wm * v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_voxel_spreads_into_a_normalised_symmetric_gaussian() {
        let dims = [21, 21, 21];
        let mut v = vec![0f32; 21 * 21 * 21];
        let centre = (10 * 21 + 10) * 21 + 10;
        v[centre] = 1.0;
        gaussian(&mut v, dims, 1.5);
        let total: f32 = v.iter().sum();
        assert!((total - 1.0).abs() < 1e-5);
        // Symmetric along each axis, and separable: (1, 0, 0) / (0, 0, 0) = exp(-1 / (2 s^2)).
        assert_eq!(v[centre + 1], v[centre - 1]);
        assert_eq!(v[centre + 21], v[centre + 21 * 21]);
        let ratio = v[centre + 1] / v[centre];
        assert!((f64::from(ratio) - (-1.0f64 / 4.5).exp()).abs() < 1e-5);
    }

    #[test]
    fn a_single_layer_is_blurred_in_the_plane_only() {
        let mut v = vec![0f32; 9 * 9];
        v[4 * 9 + 4] = 1.0;
        gaussian(&mut v, [9, 9, 1], 1.0);
        assert!((v.iter().sum::<f32>() - 1.0).abs() < 1e-3);
        assert_eq!(v[4 * 9 + 3], v[3 * 9 + 4]);
    }
}

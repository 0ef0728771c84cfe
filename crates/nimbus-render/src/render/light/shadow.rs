//! Optical depth toward a light, precomputed once per frame for every voxel (a "shadow
//! volume"), so the view march reads a voxel's shadow instead of marching toward the sun from
//! every sample.
//!
//! The sweep: slices are taken across the axis the direction is most aligned with, starting at
//! the light's side of the box. The ray from a voxel's centre toward the light meets the
//! previous slice's plane at a point whose optical depth is read there bilinearly, so
//! tau(voxel) = tau(that point) + the step's length times the mean extinction of its two ends
//! (the trapezoid rule). One pass over the volume, each slice parallel over its rows.

use glam::DVec3;
use rayon::prelude::*;

use super::volume::Field;

/// The optical depth (extinction integrated over world length) from each voxel's centre out of
/// the box toward `toward` (a direction, normalised here), on the current rayon pool.
pub fn optical_depth(sigma: &Field, toward: DVec3) -> Field {
    let g = sigma.grid;
    let d = toward.normalize_or(DVec3::Z).to_array();
    let dims = g.dims;
    let strides = [1, dims[0], dims[0] * dims[1]];
    // a: the sweep axis; b, c: the slice's axes.
    let a = (0..3)
        .max_by(|&x, &y| d[x].abs().total_cmp(&d[y].abs()))
        .unwrap_or(2);
    // b, the slice's fast axis, is the lower of the other two, so that the transposes read
    // whole runs of x wherever the sweep is not along x.
    let (b, c) = match a {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let da = d[a].abs();
    let (db, dc) = (d[b] / da, d[c] / da);
    let step = (g.voxel / da) as f32;
    let (nb, nc) = (dims[b], dims[c]);
    let slice = nb * nc;
    // Cell (s, bb, cc) of the sweep's layout: slice s along the sweep axis, contiguous, so a
    // slice is one chunk; the volume is transposed into it and back in parallel passes.
    let cell =
        move |s: usize, bb: usize, cc: usize| s * strides[a] + bb * strides[b] + cc * strides[c];
    // Along z (a high sun, the zenith in 3-D) the sweep's layout is the volume's own.
    let along_z = a == 2;
    let transposed;
    let sig: &[f32] = if along_z {
        &sigma.values
    } else {
        let mut t = vec![0f32; sigma.values.len()];
        t.par_chunks_mut(nb).enumerate().for_each(|(r, row)| {
            let (s, cc) = (r / nc, r % nc);
            for (bb, v) in row.iter_mut().enumerate() {
                *v = sigma.values[cell(s, bb, cc)];
            }
        });
        transposed = t;
        &transposed
    };
    let order: Vec<usize> = if d[a] > 0.0 {
        (0..dims[a]).rev().collect()
    } else {
        (0..dims[a]).collect()
    };
    // Each slice's optical depths from its extinctions and the previous slice's depths and
    // extinctions (read in place: no slice is copied).
    let mut swept = vec![0f32; sigma.values.len()];
    for (n, &s) in order.iter().enumerate() {
        let own = &sig[s * slice..][..slice];
        if n == 0 {
            // Half a step from the centre to the box's face.
            let here = &mut swept[s * slice..][..slice];
            here.par_iter_mut()
                .zip(own.par_iter())
                .for_each(|(t, &v)| *t = 0.5 * step * v);
            continue;
        }
        let p = order[n - 1];
        let prev_sigma = &sig[p * slice..][..slice];
        let (prev_tau, here): (&[f32], &mut [f32]) = if p < s {
            let (lo, hi) = swept.split_at_mut(s * slice);
            (&lo[p * slice..][..slice], &mut hi[..slice])
        } else {
            let (lo, hi) = swept.split_at_mut(p * slice);
            (&hi[..slice], &mut lo[s * slice..][..slice])
        };
        here.par_chunks_mut(nb).enumerate().for_each(|(cc, row)| {
            for (bb, out) in row.iter_mut().enumerate() {
                let qb = bb as f64 + db;
                let qc = cc as f64 + dc;
                let t = bilinear(prev_tau, nb, nc, qb, qc);
                let sq = bilinear(prev_sigma, nb, nc, qb, qc);
                *out = t + step * 0.5 * (own[cc * nb + bb] + sq);
            }
        });
    }
    if along_z {
        return Field {
            grid: g,
            values: swept,
        };
    }
    let [nx, ny, _] = dims;
    let mut tau = vec![0f32; sigma.values.len()];
    tau.par_chunks_mut(nx).enumerate().for_each(|(r, row)| {
        let (k, j) = (r / ny, r % ny);
        for (i, v) in row.iter_mut().enumerate() {
            let at = [i, j, k];
            *v = swept[(at[a] * nc + at[c]) * nb + at[b]];
        }
    });
    Field {
        grid: g,
        values: tau,
    }
}

/// Bilinear interpolation of a `nb` x `nc` slice at (qb, qc) in cell-centre coordinates, zero
/// outside it (the box is empty beyond its faces).
fn bilinear(v: &[f32], nb: usize, nc: usize, qb: f64, qc: f64) -> f32 {
    let (fb, fc) = (qb.floor(), qc.floor());
    let (wb, wc) = ((qb - fb) as f32, (qc - fc) as f32);
    let (ib, ic) = (fb as i64, fc as i64);
    let at = |b: i64, c: i64| -> f32 {
        if b < 0 || c < 0 || b >= nb as i64 || c >= nc as i64 {
            0.0
        } else {
            v[c as usize * nb + b as usize]
        }
    };
    let lo = at(ib, ic) * (1.0 - wb) + at(ib + 1, ic) * wb;
    let hi = at(ib, ic + 1) * (1.0 - wb) + at(ib + 1, ic + 1) * wb;
    lo * (1.0 - wc) + hi * wc
}

#[cfg(test)]
mod tests {
    use super::super::volume::VoxelBox;
    use super::*;

    fn uniform(dims: [usize; 3], sigma: f32) -> Field {
        Field {
            grid: VoxelBox {
                dims,
                origin: DVec3::ZERO,
                voxel: 0.5,
            },
            values: vec![sigma; dims.iter().product()],
        }
    }

    #[test]
    fn straight_up_through_a_uniform_box_is_sigma_times_the_height_above() {
        let f = uniform([4, 5, 10], 2.0);
        let tau = optical_depth(&f, DVec3::Z);
        for k in 0..10 {
            // From the centre of layer k to the top face: (10 - k - 0.5) voxels of 0.5.
            let want = 2.0 * 0.5 * (10.0 - k as f32 - 0.5);
            let got = tau.values[(k * 5 + 2) * 4 + 1];
            assert!((got - want).abs() < 1e-4, "layer {k}: {got} vs {want}");
        }
        // Toward -x: the depth grows with x.
        let tau = optical_depth(&f, -DVec3::X);
        assert!((tau.values[3] - 2.0 * 0.5 * 3.5).abs() < 1e-4);
    }

    #[test]
    fn a_slanted_light_sees_the_longer_path_and_leaves_the_box_sideways() {
        let f = uniform([40, 4, 20], 1.0);
        // 45 degrees in x-z: from the bottom layer the path to the top is sqrt(2) times longer,
        // until it leaves through the +x face.
        let tau = optical_depth(&f, DVec3::new(1.0, 0.0, 1.0));
        let at = |i: usize, k: usize| tau.values[(k * 4 + 1) * 40 + i];
        let want = 2f32.sqrt() * 0.5 * 19.5;
        assert!((at(5, 0) - want).abs() < 1e-3, "{} vs {want}", at(5, 0));
        // Near the +x face the ray exits after fewer voxels.
        assert!(at(38, 0) < 0.2 * at(5, 0));
    }
}

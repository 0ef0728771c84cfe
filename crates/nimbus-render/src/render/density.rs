//! Density estimation (the flam3 renderer's "density filter"): each pixel's hits are spread with
//! a kernel whose radius shrinks as the pixel's hit count grows,
//! `radius = max(min_radius, max_radius / hits ^ curve)` output pixels. A pixel hit a few times
//! becomes a soft blob, so sparse regions turn from speckle into haze; a pixel hit thousands of
//! times keeps (nearly) its own cell, so converged detail stays sharp.
//!
//! The kernel is a Gaussian with standard deviation radius / 2, cut off at the radius and
//! normalised to sum 1 (so hits are moved, never created), sampled on the supersampled raster:
//! each raster cell is spread, the radius is scaled by the supersampling factor, and `hits` is
//! the count of the whole output pixel the cell belongs to (its s x s cells summed), as flam3
//! sums the density over an oversampling block.
//! Radii are rounded to quarter cells so that a frame needs only a few kernels. The spreading
//! runs in raster order on one thread in f32, with weights from `libm`: the same histogram
//! gives the same bits everywhere.

use super::Histogram;
use nimbus_base::style::DensityFilter;

/// Hit densities as real numbers: counts, and with colour the sums of the hits' linear-light
/// colours (channel values in [0, 1]), on the raster of a [`Histogram`].
#[derive(Debug, Clone, PartialEq)]
pub struct Density {
    /// Raster width.
    pub(crate) width: u32,
    /// Raster height.
    pub(crate) height: u32,
    /// Hits per cell.
    pub(crate) counts: Vec<f32>,
    /// Summed colours per cell.
    pub(crate) colour: Option<Vec<[f32; 3]>>,
}

impl Density {
    /// The histogram's integers as reals (colour sums scaled from 0..=255 levels to [0, 1]).
    pub fn from_histogram(h: &Histogram) -> Self {
        Self {
            width: h.width,
            height: h.height,
            counts: h.counts.iter().map(|&c| c as f32).collect(),
            colour: h.colour.as_ref().map(|sums| {
                let mut colour = Vec::with_capacity(sums.len());
                sums.for_each_total(|[_, r, g, b]| {
                    colour.push([r, g, b].map(|v| (v as f64 / 255.0) as f32));
                });
                colour
            }),
        }
    }
}

/// Kernel radii are multiples of this many raster cells.
const RADIUS_STEP: f64 = 0.25;

/// A kernel: taps (dx, dy, weight) with weights summing to 1.
type Kernel = Vec<(i32, i32, f32)>;

fn kernel(radius: f64) -> Kernel {
    if radius < 0.5 {
        return vec![(0, 0, 1.0)];
    }
    let reach = radius.floor() as i32;
    let two_var = 2.0 * (0.5 * radius) * (0.5 * radius);
    let mut taps = Vec::new();
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            let d2 = f64::from(dx * dx + dy * dy);
            if d2 <= radius * radius {
                taps.push((dx, dy, libm::exp(-d2 / two_var)));
            }
        }
    }
    let total: f64 = taps.iter().map(|t| t.2).sum();
    taps.into_iter()
        .map(|(dx, dy, w)| (dx, dy, (w / total) as f32))
        .collect()
}

/// The hit count of each output pixel: the sum of its `ss` x `ss` raster cells (row-major,
/// `width / ss` per row; a partial block at the right or bottom edge is summed as far as it
/// goes).
fn pixel_hits(hist: &Histogram, ss: usize) -> Vec<u64> {
    let (w, h) = (hist.width as usize, hist.height as usize);
    let (pw, ph) = ((w / ss).max(1), (h / ss).max(1));
    let mut out = vec![0u64; pw * ph];
    for (y, row) in hist.counts.chunks_exact(w).enumerate() {
        let py = (y / ss).min(ph - 1);
        for (x, &c) in row.iter().enumerate() {
            out[py * pw + (x / ss).min(pw - 1)] += u64::from(c);
        }
    }
    out
}

/// Spreads the hits of `hist` (rendered at `ss` x `ss` supersampling) with `filter`.
pub fn density_filter(hist: &Histogram, ss: u32, filter: &DensityFilter) -> Density {
    let (w, h) = (hist.width as usize, hist.height as usize);
    let scale = f64::from(ss.max(1));
    let max_r = filter.max_radius * scale;
    let min_r = filter.min_radius * scale;
    let steps = (max_r / RADIUS_STEP).round() as usize + 1;
    // Built when first needed: a frame uses a few of them.
    let mut kernels: Vec<Option<Kernel>> = vec![None; steps];
    let mut out = Density {
        width: hist.width,
        height: hist.height,
        counts: vec![0.0; w * h],
        colour: hist.colour.as_ref().map(|_| vec![[0.0; 3]; w * h]),
    };
    let block = ss.max(1) as usize;
    let hits = pixel_hits(hist, block);
    let (pw, ph) = ((w / block).max(1), (h / block).max(1));
    for (i, &c) in hist.counts.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let (x, y) = (i % w, i / w);
        let n = hits[(y / block).min(ph - 1) * pw + (x / block).min(pw - 1)];
        let r = (max_r / libm::pow(n as f64, filter.curve)).max(min_r);
        let k = ((r / RADIUS_STEP).round() as usize).min(steps - 1);
        let taps = kernels[k].get_or_insert_with(|| kernel(k as f64 * RADIUS_STEP));
        let (x, y) = (x as i32, y as i32);
        let count = c as f32;
        let colour = hist
            .colour
            .as_ref()
            .map(|s| s.get(i).map(|v| (v as f64 / 255.0) as f32));
        for &(dx, dy, wt) in taps.iter() {
            let (tx, ty) = (x + dx, y + dy);
            if tx < 0 || ty < 0 || tx >= w as i32 || ty >= h as i32 {
                continue;
            }
            let j = ty as usize * w + tx as usize;
            out.counts[j] += wt * count;
            if let (Some(dst), Some(src)) = (out.colour.as_mut(), colour) {
                for ch in 0..3 {
                    dst[j][ch] += wt * src[ch];
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hist(w: u32, h: u32, hits: &[(usize, u32)]) -> Histogram {
        let mut counts = vec![0; (w * h) as usize];
        for &(i, c) in hits {
            counts[i] = c;
        }
        Histogram::from_counts(w, h, counts)
    }

    #[test]
    fn kernels_sum_to_one_and_shrink_with_density() {
        for r in [0.0, 0.4, 1.0, 2.75, 6.0] {
            let total: f32 = kernel(r).iter().map(|t| t.2).sum();
            assert!((total - 1.0).abs() < 1e-5, "radius {r}: {total}");
        }
        assert_eq!(kernel(0.3).len(), 1);
        // A lone hit spreads over about pi r^2 cells; a dense cell stays put.
        let f = DensityFilter {
            max_radius: 4.0,
            min_radius: 0.0,
            curve: 0.5,
        };
        let sparse = density_filter(&hist(21, 21, &[(220, 1)]), 1, &f);
        let spread = sparse.counts.iter().filter(|&&v| v > 0.0).count();
        assert_eq!(spread, kernel(4.0).len());
        assert!((sparse.counts.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        let dense = density_filter(&hist(21, 21, &[(220, 10_000)]), 1, &f);
        assert_eq!(dense.counts[220], 10_000.0);
        assert_eq!(dense.counts.iter().filter(|&&v| v > 0.0).count(), 1);
    }

    #[test]
    fn min_radius_and_supersampling_widen_the_kernel() {
        let f = DensityFilter {
            max_radius: 1.0,
            min_radius: 1.0,
            curve: 1.0,
        };
        let one = density_filter(&hist(21, 21, &[(220, 10_000)]), 1, &f);
        let two = density_filter(&hist(21, 21, &[(220, 10_000)]), 2, &f);
        let lit = |d: &Density| d.counts.iter().filter(|&&v| v > 0.0).count();
        assert_eq!(lit(&one), kernel(1.0).len());
        assert_eq!(lit(&two), kernel(2.0).len());
    }
}

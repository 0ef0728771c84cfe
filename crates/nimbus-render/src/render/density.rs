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
use nimbus_base::style::{DensityFilter, MAX_FILTER_RADIUS};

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

/// Taps the kernel cache holds before it is emptied (12 bytes each: 48 MiB). The weights are
/// the same whether a kernel is cached or rebuilt, so the cache never changes a pixel.
const CACHE_TAPS: u64 = 1 << 22;

/// A kernel: taps (dx, dy, weight) with weights summing to 1 over the whole disk (the taps
/// that could never land on the raster are left out, see [`kernel`]).
type Kernel = Vec<(i32, i32, f32)>;

/// The kernel of `radius` raster cells, keeping only the taps with |dx| <= `reach_x` and
/// |dy| <= `reach_y`: from a raster `w` x `h` no tap further than w - 1 across or h - 1 down
/// lands anywhere, so a kernel wider than the raster spreads exactly as the whole disk would
/// (its weights are normalised over the whole disk). Its size is bounded by the raster's.
fn kernel(radius: f64, reach_x: u32, reach_y: u32) -> Kernel {
    if radius < 0.5 {
        return vec![(0, 0, 1.0)];
    }
    let reach = radius.floor() as i64;
    let (rx, ry) = (reach.min(i64::from(reach_x)), reach.min(i64::from(reach_y)));
    let two_var = 2.0 * (0.5 * radius) * (0.5 * radius);
    let mut taps = Vec::new();
    for dy in -ry..=ry {
        for dx in -rx..=rx {
            let d2 = (dx * dx + dy * dy) as f64;
            if d2 <= radius * radius {
                taps.push((dx as i32, dy as i32, libm::exp(-d2 / two_var)));
            }
        }
    }
    let total: f64 = if (rx, ry) == (reach, reach) {
        taps.iter().map(|t| t.2).sum()
    } else {
        disk_total(radius, two_var)
    };
    taps.into_iter()
        .map(|(dx, dy, w)| (dx, dy, (w / total) as f32))
        .collect()
}

/// The sum of exp(-d^2 / two_var) over the lattice points of the disk of `radius`, row by row
/// (exp(-(x^2 + y^2) / v) = exp(-x^2 / v) exp(-y^2 / v)): linear in the radius, for a kernel
/// whose taps are clipped to the raster.
fn disk_total(radius: f64, two_var: f64) -> f64 {
    let reach = radius.floor() as i64;
    let r2 = radius * radius;
    let g: Vec<f64> = (0..=reach)
        .map(|d| libm::exp(-((d * d) as f64) / two_var))
        .collect();
    // row[m] = the sum over dx in -m..=m of g(|dx|).
    let mut row = Vec::with_capacity(g.len());
    let mut acc = 0.0;
    for (d, &v) in g.iter().enumerate() {
        acc += if d == 0 { v } else { 2.0 * v };
        row.push(acc);
    }
    let mut total = 0.0;
    let mut m = reach;
    for dy in 0..=reach {
        while m > 0 && (m * m + dy * dy) as f64 > r2 {
            m -= 1;
        }
        let line = g[dy as usize] * row[m as usize];
        total += if dy == 0 { line } else { 2.0 * line };
    }
    total
}

/// The radius of `filter` in raster cells at `ss` x `ss` supersampling, each radius at most
/// [`MAX_FILTER_RADIUS`] output pixels.
fn raster_radii(filter: &DensityFilter, ss: u32) -> (f64, f64) {
    let scale = f64::from(ss.max(1));
    let clamp = |r: f64| r.clamp(0.0, MAX_FILTER_RADIUS) * scale;
    (clamp(filter.max_radius), clamp(filter.min_radius))
}

/// The most memory [`density_filter`] allocates for a `width` x `height` raster (the
/// supersampled cloud panel) at `ss` x `ss` supersampling: the spread counts (and colours),
/// the output pixels' hit counts and the kernels (the cache and the largest kernel).
pub fn density_memory(
    width: u32,
    height: u32,
    ss: u32,
    filter: &DensityFilter,
    colour: bool,
) -> u64 {
    let cells = u64::from(width) * u64::from(height);
    let block = u64::from(ss.max(1));
    let pixels = (u64::from(width) / block).max(1) * (u64::from(height) / block).max(1);
    let (max_r, _) = raster_radii(filter, ss);
    let reach = max_r.floor() as u64;
    let side = |n: u32| 2 * reach.min(u64::from(n.saturating_sub(1))) + 1;
    let largest = side(width) * side(height);
    let kernels =
        largest + CACHE_TAPS.min(largest.saturating_mul((max_r / RADIUS_STEP) as u64 + 1));
    cells * if colour { 16 } else { 4 } + pixels * 8 + kernels * 12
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

/// Kernels by radius step, built when first needed (a frame uses a few of them) and dropped
/// together when they would hold more than [`CACHE_TAPS`] taps.
struct Kernels {
    built: Vec<Option<Kernel>>,
    taps: u64,
    reach: (u32, u32),
}

impl Kernels {
    fn get(&mut self, k: usize) -> &Kernel {
        if self.built[k].is_none() {
            let taps = kernel(k as f64 * RADIUS_STEP, self.reach.0, self.reach.1);
            if self.taps + taps.len() as u64 > CACHE_TAPS {
                self.built.iter_mut().for_each(|b| *b = None);
                self.taps = 0;
            }
            self.taps += taps.len() as u64;
            self.built[k] = Some(taps);
        }
        self.built[k].get_or_insert_with(Vec::new)
    }
}

/// Spreads the hits of `hist` (rendered at `ss` x `ss` supersampling) with `filter` (radii
/// beyond [`MAX_FILTER_RADIUS`] count as that radius); its memory is [`density_memory`].
pub fn density_filter(hist: &Histogram, ss: u32, filter: &DensityFilter) -> Density {
    let (w, h) = (hist.width as usize, hist.height as usize);
    let (max_r, min_r) = raster_radii(filter, ss);
    let last = (max_r / RADIUS_STEP).round() as usize;
    let mut kernels = Kernels {
        // At most MAX_FILTER_RADIUS * 8 * 4 + 1 slots.
        built: vec![None; last + 1],
        taps: 0,
        reach: (hist.width.saturating_sub(1), hist.height.saturating_sub(1)),
    };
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
        let k = ((r / RADIUS_STEP).round() as usize).min(last);
        let taps = kernels.get(k);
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
            let total: f32 = kernel(r, 100, 100).iter().map(|t| t.2).sum();
            assert!((total - 1.0).abs() < 1e-5, "radius {r}: {total}");
        }
        assert_eq!(kernel(0.3, 100, 100).len(), 1);
        // A lone hit spreads over about pi r^2 cells; a dense cell stays put.
        let f = DensityFilter {
            max_radius: 4.0,
            min_radius: 0.0,
            curve: 0.5,
        };
        let sparse = density_filter(&hist(21, 21, &[(220, 1)]), 1, &f);
        let spread = sparse.counts.iter().filter(|&&v| v > 0.0).count();
        assert_eq!(spread, kernel(4.0, 20, 20).len());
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
        assert_eq!(lit(&one), kernel(1.0, 20, 20).len());
        assert_eq!(lit(&two), kernel(2.0, 20, 20).len());
    }

    #[test]
    fn clipped_kernels_spread_as_the_whole_disk() {
        // The disk's total row by row is the tap-by-tap sum.
        for r in [0.5f64, 1.0, 2.75, 9.25, 40.0] {
            let two_var = 2.0 * (0.5 * r) * (0.5 * r);
            let whole: f64 = {
                let reach = r.floor() as i64;
                let mut t = 0.0;
                for dy in -reach..=reach {
                    for dx in -reach..=reach {
                        let d2 = (dx * dx + dy * dy) as f64;
                        if d2 <= r * r {
                            t += libm::exp(-d2 / two_var);
                        }
                    }
                }
                t
            };
            assert!(
                (disk_total(r, two_var) / whole - 1.0).abs() < 1e-12,
                "radius {r}"
            );
        }
        // A 40-cell kernel on a 9 x 5 raster: each tap weighs what the whole kernel gives it.
        let full = kernel(40.0, 100, 100);
        let clipped = kernel(40.0, 8, 4);
        assert_eq!(clipped.len(), 17 * 9);
        for &(dx, dy, w) in &clipped {
            let same = full.iter().find(|t| (t.0, t.1) == (dx, dy)).unwrap();
            assert!((same.2 / w - 1.0).abs() < 1e-5, "({dx}, {dy})");
        }
    }

    #[test]
    fn huge_radii_are_the_largest_radius_and_stay_small() {
        let h = hist(64, 32, &[(100, 1), (1000, 3), (2047, 1)]);
        let at = |r: f64| DensityFilter {
            max_radius: r,
            min_radius: 0.0,
            curve: 0.4,
        };
        let cap = density_filter(&h, 1, &at(MAX_FILTER_RADIUS));
        for r in [3000.0, 4.6e18, 1e19, 1e308, f64::INFINITY] {
            assert_eq!(density_filter(&h, 1, &at(r)), cap, "radius {r}");
            // The kernels are clipped to the raster: a few MiB, not gigabytes.
            assert!(density_memory(64, 32, 1, &at(r), false) < 64 << 20);
        }
        // Hits are moved, never created (the clipped taps fall outside the raster).
        assert!(cap.counts.iter().sum::<f32>() <= 5.0 + 1e-3);
    }
}

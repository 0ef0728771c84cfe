//! Statistics of a cloud picture that real clouds are known by (issue 23): the slope of its brightness field's power spectrum
//! (E(k) ∝ k^(−5/3) for Landsat cloud fields, Cahalan and Snider 1989), the box-counting
//! dimension of its outline (≈ 1.35, Lovejoy 1982), how much of its bounding box it fills, and
//! how nearly it is its own mirror image.
//!
//! The field: the picture's alpha where it has one, else the distance of each pixel's
//! linear-light luminance from the median luminance (the sky), on the centred N × N crop
//! (N the shorter side).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

/// A square field of values, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Field2 {
    /// Side.
    pub n: usize,
    /// `n * n` values.
    pub values: Vec<f64>,
}

impl Field2 {
    /// The field of an image of `width` x `height` pixels with `channels` 8-bit channels
    /// (1 grey, 2 grey-alpha, 3 RGB, 4 RGBA): alpha where there is one, else the luminance's
    /// distance from its median, on the centred square crop.
    pub fn of_image(width: usize, height: usize, channels: usize, data: &[u8]) -> Field2 {
        let n = width.min(height);
        let (x0, y0) = ((width - n) / 2, (height - n) / 2);
        let px = |x: usize, y: usize| &data[((y0 + y) * width + x0 + x) * channels..][..channels];
        let lin = |v: u8| nimbus_base::style::srgb_to_linear(f64::from(v) / 255.0);
        let mut values = Vec::with_capacity(n * n);
        for y in 0..n {
            for x in 0..n {
                let p = px(x, y);
                values.push(match channels {
                    2 => f64::from(p[1]) / 255.0,
                    4 => f64::from(p[3]) / 255.0,
                    3 => 0.2126 * lin(p[0]) + 0.7152 * lin(p[1]) + 0.0722 * lin(p[2]),
                    _ => lin(p[0]),
                });
            }
        }
        if channels == 1 || channels == 3 {
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            let median = sorted[sorted.len() / 2];
            for v in &mut values {
                *v = (*v - median).abs();
            }
        }
        Field2 { n, values }
    }
}

/// A least-squares line through log-log points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// The slope.
    pub slope: f64,
    /// The range of the abscissa fitted (wavenumbers, or box sizes), inclusive.
    pub range: [f64; 2],
    /// The coefficient of determination.
    pub r2: f64,
}

/// The line through (ln x, ln y).
fn log_fit(points: &[(f64, f64)]) -> Fit {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return Fit {
            slope: f64::NAN,
            range: [f64::NAN; 2],
            r2: f64::NAN,
        };
    }
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let xs = points.iter().map(|p| p.0).filter(|x| *x > 0.0);
    Fit {
        slope: sxy / sxx,
        range: [
            xs.clone().fold(f64::INFINITY, f64::min),
            xs.fold(f64::NEG_INFINITY, f64::max),
        ],
        r2: if syy > 0.0 {
            sxy * sxy / (sxx * syy)
        } else {
            1.0
        },
    }
}

/// The 1-D-equivalent power spectrum E(k), k = 0..n/2 cycles per image: |FFT|² of the
/// mean-subtracted, Hann-windowed field summed over annuli of radius k (rounded).
pub fn spectrum(f: &Field2) -> Vec<f64> {
    let n = f.n;
    let mean = f.values.iter().sum::<f64>() / (n * n) as f64;
    let hann: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos())
        .collect();
    let mut grid: Vec<Complex<f64>> = (0..n * n)
        .map(|i| Complex::new((f.values[i] - mean) * hann[i / n] * hann[i % n], 0.0))
        .collect();
    fft2(&mut grid, n, false);
    let mut e = vec![0.0; n / 2 + 1];
    let freq = |i: usize| {
        if i <= n / 2 {
            i as f64
        } else {
            i as f64 - n as f64
        }
    };
    for y in 0..n {
        for x in 0..n {
            let k = (freq(x).hypot(freq(y))).round() as usize;
            if k < e.len() {
                e[k] += grid[y * n + x].norm_sqr();
            }
        }
    }
    e
}

/// The 2-D discrete Fourier transform of an `n` x `n` row-major grid, in place (unnormalised;
/// `inverse` for the inverse transform): the rows' transforms, then the columns'.
pub(crate) fn fft2(grid: &mut [Complex<f64>], n: usize, inverse: bool) {
    let mut planner = FftPlanner::new();
    let fft = if inverse {
        planner.plan_fft_inverse(n)
    } else {
        planner.plan_fft_forward(n)
    };
    for row in grid.chunks_mut(n) {
        fft.process(row);
    }
    let mut column = vec![Complex::new(0.0, 0.0); n];
    for x in 0..n {
        for y in 0..n {
            column[y] = grid[y * n + x];
        }
        fft.process(&mut column);
        for y in 0..n {
            grid[y * n + x] = column[y];
        }
    }
}

/// The spectral slope: E(k) fitted on k in [4, n/8).
pub fn spectral_slope(f: &Field2) -> Fit {
    let e = spectrum(f);
    let points: Vec<(f64, f64)> = (4..f.n / 8).map(|k| (k as f64, e[k])).collect();
    log_fit(&points)
}

/// The mask "field > 10 % of its 99th percentile".
pub fn mask(f: &Field2) -> Vec<bool> {
    let mut sorted = f.values.clone();
    sorted.sort_by(f64::total_cmp);
    let p99 = sorted[(sorted.len() * 99 / 100).min(sorted.len() - 1)];
    f.values.iter().map(|&v| v > 0.1 * p99).collect()
}

/// The box counts of the outline: the boundary pixels of the mask (mask pixels with a
/// 4-neighbour outside it, the picture's edge counting as outside), counted in boxes of 2, 4,
/// ... up to n/16 pixels: (box size, boxes holding a boundary pixel).
pub fn box_counts(f: &Field2) -> Vec<(f64, f64)> {
    let n = f.n;
    let m = mask(f);
    let inside = |x: i64, y: i64| {
        x >= 0 && y >= 0 && x < n as i64 && y < n as i64 && m[y as usize * n + x as usize]
    };
    let mut boundary = Vec::new();
    for y in 0..n as i64 {
        for x in 0..n as i64 {
            if inside(x, y)
                && !(inside(x - 1, y) && inside(x + 1, y) && inside(x, y - 1) && inside(x, y + 1))
            {
                boundary.push((x as usize, y as usize));
            }
        }
    }
    let mut counts = Vec::new();
    let mut size = 2;
    while size <= n / 16 {
        let cells = n.div_ceil(size);
        let mut hit = vec![false; cells * cells];
        for &(x, y) in &boundary {
            hit[(y / size) * cells + x / size] = true;
        }
        counts.push((size as f64, hit.iter().filter(|&&h| h).count() as f64));
        size *= 2;
    }
    counts
}

/// The outline's box-counting dimension: the slope of ln count against ln (1 / size) over the
/// [`box_counts`]; the fit's range is the box sizes.
pub fn outline_dimension(f: &Field2) -> Fit {
    let counts = box_counts(f);
    let points: Vec<(f64, f64)> = counts.iter().map(|&(s, c)| (1.0 / s, c)).collect();
    let mut fit = log_fit(&points);
    fit.range = [
        counts.first().map_or(f64::NAN, |c| c.0),
        counts.last().map_or(f64::NAN, |c| c.0),
    ];
    fit
}

/// The fraction of the mask's bounding box that the mask fills (0 for an empty mask).
pub fn fill(f: &Field2) -> f64 {
    let n = f.n;
    let m = mask(f);
    let (mut lo, mut hi) = ((n, n), (0, 0));
    let mut count = 0usize;
    for (i, &v) in m.iter().enumerate() {
        if v {
            let (x, y) = (i % n, i / n);
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
            count += 1;
        }
    }
    if count == 0 {
        return 0.0;
    }
    count as f64 / ((hi.0 - lo.0 + 1) * (hi.1 - lo.1 + 1)) as f64
}

/// The mirror score: the correlation of the field, averaged over blocks of n/64 pixels, with
/// its left-right mirror image about its centroid (1: exactly symmetric).
pub fn mirror(f: &Field2) -> f64 {
    let n = f.n;
    let b = (n / 64).max(1);
    let m = n / b;
    let mut blocks = vec![0.0; m * m];
    for y in 0..m * b {
        for x in 0..m * b {
            blocks[(y / b) * m + x / b] += f.values[y * n + x];
        }
    }
    let total: f64 = blocks.iter().sum();
    if total <= 0.0 {
        return f64::NAN;
    }
    let cx = blocks
        .iter()
        .enumerate()
        .map(|(i, v)| ((i % m) as f64 + 0.5) * v)
        .sum::<f64>()
        / total;
    // Pairs (x, y) and its mirror 2 cx - x, read by linear interpolation between blocks.
    let at = |x: f64, y: usize| -> Option<f64> {
        let x = x - 0.5;
        if x < 0.0 || x > (m - 1) as f64 {
            return None;
        }
        let i = x.floor() as usize;
        let w = x - i as f64;
        let j = (i + 1).min(m - 1);
        Some(blocks[y * m + i] * (1.0 - w) + blocks[y * m + j] * w)
    };
    let mut pairs = Vec::new();
    for y in 0..m {
        for x in 0..m {
            let c = x as f64 + 0.5;
            if let Some(v) = at(2.0 * cx - c, y) {
                pairs.push((blocks[y * m + x], v));
            }
        }
    }
    let k = pairs.len() as f64;
    let (ma, mb) = (
        pairs.iter().map(|p| p.0).sum::<f64>() / k,
        pairs.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let cov: f64 = pairs.iter().map(|p| (p.0 - ma) * (p.1 - mb)).sum();
    let va: f64 = pairs.iter().map(|p| (p.0 - ma).powi(2)).sum();
    let vb: f64 = pairs.iter().map(|p| (p.1 - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_base::rng::WyRand;

    /// A Gaussian random field whose 1-D-equivalent spectrum falls as k^(−beta): amplitude
    /// |k|^(−(beta + 1) / 2) with random phases, inverse-transformed (the real part).
    fn gaussian_field(n: usize, beta: f64, seed: u64) -> Field2 {
        let mut rng = WyRand::new(seed);
        let freq = |i: usize| {
            if i <= n / 2 {
                i as f64
            } else {
                i as f64 - n as f64
            }
        };
        let mut grid: Vec<Complex<f64>> = (0..n * n)
            .map(|i| {
                let k = freq(i % n).hypot(freq(i / n));
                let phase = std::f64::consts::TAU * f64::from(rng.next_f32());
                if k == 0.0 {
                    Complex::new(0.0, 0.0)
                } else {
                    Complex::from_polar(k.powf(-(beta + 1.0) / 2.0), phase)
                }
            })
            .collect();
        fft2(&mut grid, n, true);
        Field2 {
            n,
            values: grid.iter().map(|c| c.re).collect(),
        }
    }

    #[test]
    fn gaussian_fields_of_known_spectra_give_their_slopes() {
        for (beta, seed) in [(5.0 / 3.0, 1), (1.0, 2)] {
            let fit = spectral_slope(&gaussian_field(512, beta, seed));
            assert!(
                (fit.slope + beta).abs() < 0.1,
                "beta {beta}: slope {}",
                fit.slope
            );
            assert!(fit.r2 > 0.9);
            assert_eq!(fit.range, [4.0, 63.0]);
        }
    }

    /// A filled shape (1 inside, 0 outside) on an n x n grid.
    fn shape(n: usize, inside: impl Fn(f64, f64) -> bool) -> Field2 {
        Field2 {
            n,
            values: (0..n * n)
                .map(|i| {
                    let (x, y) = ((i % n) as f64 + 0.5, (i / n) as f64 + 0.5);
                    f64::from(u8::from(inside(x, y)))
                })
                .collect(),
        }
    }

    /// A filled polygon (even-odd rule) on an n x n grid, by scanlines through pixel centres.
    fn polygon(n: usize, poly: &[(f64, f64)]) -> Field2 {
        let mut values = vec![0.0; n * n];
        for y in 0..n {
            let yc = y as f64 + 0.5;
            let mut xs: Vec<f64> = Vec::new();
            for i in 0..poly.len() {
                let ((xi, yi), (xj, yj)) = (poly[i], poly[(i + 1) % poly.len()]);
                if (yi > yc) != (yj > yc) {
                    xs.push(xi + (yc - yi) * (xj - xi) / (yj - yi));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let from = (pair[0] - 0.5).ceil().max(0.0) as usize;
                let to = ((pair[1] - 0.5).floor() as i64).min(n as i64 - 1);
                for x in from as i64..=to {
                    values[y * n + x as usize] = 1.0;
                }
            }
        }
        Field2 { n, values }
    }

    /// The Koch snowflake of `levels` subdivisions around (c, c) with circumradius r.
    fn koch(levels: u32, c: f64, r: f64) -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = (0..3)
            .map(|i| {
                let a = std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * f64::from(i) / 3.0;
                (c + r * a.cos(), c - r * a.sin())
            })
            .collect();
        for _ in 0..levels {
            let mut next = Vec::with_capacity(pts.len() * 4);
            for i in 0..pts.len() {
                let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                let d = ((b.0 - a.0) / 3.0, (b.1 - a.1) / 3.0);
                let p = (a.0 + d.0, a.1 + d.1);
                let q = (a.0 + 2.0 * d.0, a.1 + 2.0 * d.1);
                // The bump's apex: the middle third turned outwards by 60 degrees.
                let (s, co) = (
                    -(std::f64::consts::PI / 3.0).sin(),
                    (std::f64::consts::PI / 3.0).cos(),
                );
                let apex = (p.0 + d.0 * co - d.1 * s, p.1 + d.0 * s + d.1 * co);
                next.extend([a, p, apex, q]);
            }
            pts = next;
        }
        pts
    }

    #[test]
    fn a_disc_has_outline_dimension_one_and_a_koch_snowflake_log4_over_log3() {
        let n = 1024;
        let disc = shape(n, |x, y| (x - 512.0).hypot(y - 512.0) < 400.0);
        let d = outline_dimension(&disc).slope;
        assert!((d - 1.0).abs() < 0.06, "disc {d}");
        assert!((fill(&disc) - std::f64::consts::FRAC_PI_4).abs() < 0.01);
        let flake = koch(5, 512.0, 420.0);
        let snow = polygon(n, &flake);
        let k = outline_dimension(&snow).slope;
        assert!((k - 4f64.ln() / 3f64.ln()).abs() < 0.06, "koch {k}");
    }

    #[test]
    fn an_exactly_mirrored_picture_scores_one_and_a_lopsided_one_less() {
        let n = 256;
        let symmetric = shape(n, |x, y| (x - 128.0).abs() + 0.5 * (y - 100.0).abs() < 60.0);
        assert!((mirror(&symmetric) - 1.0).abs() < 1e-9);
        let mut f = gaussian_field(n, 5.0 / 3.0, 3);
        // A cloud-like field is >= 0 (an opacity, a distance from the sky's luminance).
        f.values.iter_mut().for_each(|v| *v = v.abs());
        let m = f.n;
        for y in 0..m {
            for x in 0..m / 2 {
                f.values[y * m + (m - 1 - x)] = f.values[y * m + x];
            }
        }
        assert!(mirror(&f) > 0.97);
        let lopsided = shape(n, |x, y| {
            (x - 80.0).hypot(y - 128.0) < 50.0 || (x > 150.0 && x < 240.0 && y > 40.0 && y < 70.0)
        });
        assert!(mirror(&lopsided) < 0.8);
    }

    #[test]
    fn an_image_s_field_is_its_alpha_or_its_distance_from_the_median_luminance() {
        // 3 x 2 RGBA: the square crop is 2 x 2 from x = 0 (centred: (3 - 2) / 2 = 0).
        let rgba: Vec<u8> = (0..6).flat_map(|i| [9, 9, 9, 40 * i as u8]).collect();
        let f = Field2::of_image(3, 2, 4, &rgba);
        assert_eq!(f.n, 2);
        assert_eq!(
            f.values,
            vec![0.0, 40.0 / 255.0, 120.0 / 255.0, 160.0 / 255.0]
        );
        let grey = [10u8, 10, 10, 200];
        let g = Field2::of_image(2, 2, 1, &grey);
        assert!(g.values[..3].iter().all(|&v| v == 0.0) && g.values[3] > 0.5);
    }
}

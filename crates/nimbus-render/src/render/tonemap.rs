//! Tone mapping: hit counts to brightness in [0, 1], box-filtered from the supersampled raster.
//!
//! Every transcendental function here comes from `libm` (pure Rust), evaluated once per distinct
//! count into a lookup table, so the same histogram gives the same bytes on every platform.
//!
//! The passes run on rayon's current pool (the frame's, see `frame.rs`), row by row or in
//! stretches of cells: each output value is computed exactly as in one sequential pass (the
//! same additions in the same order), so the thread count never changes a byte.

use rayon::prelude::*;

use super::Histogram;
use super::density::Density;
use nimbus_base::style::ToneMap;

/// Percentile of hit-pixel counts used as the white point.
const WHITE_PERCENTILE: f64 = 0.995;
/// Largest lookup table; counts beyond it are evaluated directly (they are rare).
const MAX_LUT: usize = 1 << 20;

/// The count at the white-point percentile among hit pixels (1 when nothing was hit).
///
/// A counting pass (a table of how many pixels have each count, with the rare counts beyond the
/// table kept aside) finds it in one linear scan without copying or sorting the histogram.
pub fn white_point(hist: &Histogram) -> u32 {
    const TABLE: usize = 1 << 16;
    // Stretches of 2^20 cells are counted in parallel and their tables added (integers).
    let (freq, mut beyond) = hist
        .counts
        .par_chunks(1 << 20)
        .map(|stretch| {
            let mut freq = vec![0u64; TABLE];
            let mut beyond: Vec<u32> = Vec::new();
            for &c in stretch {
                match freq.get_mut(c as usize) {
                    Some(f) => *f += 1,
                    None => beyond.push(c),
                }
            }
            (freq, beyond)
        })
        .reduce(
            || (vec![0u64; TABLE], Vec::new()),
            |(mut fa, mut ba), (fb, bb)| {
                fa.iter_mut().zip(&fb).for_each(|(a, b)| *a += b);
                ba.extend(bb);
                (fa, ba)
            },
        );
    let hits = hist.counts.len() as u64 - freq[0];
    if hits == 0 {
        return 1;
    }
    let k = ((hits - 1) as f64 * WHITE_PERCENTILE) as u64;
    let mut seen = 0u64;
    for (c, &f) in freq.iter().enumerate().skip(1) {
        seen += f;
        if seen > k {
            return c as u32;
        }
    }
    let rank = ((k - seen) as usize).min(beyond.len() - 1);
    let (_, v, _) = beyond.select_nth_unstable(rank);
    *v
}

/// Brightness of a pixel hit `c` times.
fn brightness(tone: &ToneMap, white: u32, c: u32) -> f32 {
    if c == 0 {
        return 0.0;
    }
    let v = match *tone {
        ToneMap::Points => 1.0,
        ToneMap::Density { floor, saturation } => {
            let sat = f64::from(saturation.unwrap_or(white).max(2));
            floor + (1.0 - floor) * ((f64::from(c) - 1.0) / (sat - 1.0)).min(1.0)
        }
        ToneMap::Log { exposure, gamma } => {
            let x = exposure * libm::log1p(f64::from(c)) / libm::log1p(f64::from(white.max(1)));
            libm::pow(x.clamp(0.0, 1.0), 1.0 / gamma)
        }
    };
    v.clamp(0.0, 1.0) as f32
}

/// Brightness of a real-valued density `c` (a density-filtered cell): as [`brightness`] at
/// whole counts; below one hit, `points` and `density` fade in linearly to their one-hit
/// brightness, `log` follows its curve.
fn brightness_real(tone: &ToneMap, white: u32, c: f64) -> f32 {
    if c <= 0.0 {
        return 0.0;
    }
    let v = match *tone {
        ToneMap::Points => c.min(1.0),
        ToneMap::Density { floor, .. } if c < 1.0 => c * floor,
        ToneMap::Density { floor, saturation } => {
            let sat = f64::from(saturation.unwrap_or(white).max(2));
            floor + (1.0 - floor) * ((c - 1.0) / (sat - 1.0)).min(1.0)
        }
        ToneMap::Log { exposure, gamma } => {
            let x = exposure * libm::log1p(c) / libm::log1p(f64::from(white.max(1)));
            libm::pow(x.clamp(0.0, 1.0), 1.0 / gamma)
        }
    };
    v.clamp(0.0, 1.0) as f32
}

/// A tone-mapped cloud at output resolution: each pixel's brightness and, with colour, its
/// mean linear-light colour (the mean over its subpixels weighted by their brightness).
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Brightness in [0, 1].
    pub(crate) alpha: Vec<f32>,
    /// Mean colour, linear light; black where the brightness is 0.
    pub(crate) colour: Option<Vec<[f32; 3]>>,
}

/// Tone-maps real-valued densities rendered at `ss` x `ss` supersampling, with the white point
/// `white` (of the unfiltered histogram, so a filter reshapes the cloud without re-exposing it).
/// Whole counts get exactly the brightness [`tone_map`] gives them.
pub fn tone_map_density(d: &Density, ss: u32, tone: &ToneMap, white: u32) -> Layer {
    let colour = d.colour.as_deref().map(|c| move |i: usize| c[i]);
    tone_map_cells(d.width, d.height, |i| d.counts[i], colour, ss, tone, white)
}

/// [`tone_map_density`] of [`Density::from_histogram`]`(hist)`, read straight from the histogram:
/// the same numbers without a 16-byte-per-cell copy of the raster (256 MB at 4096²).
pub fn tone_map_histogram(hist: &Histogram, ss: u32, tone: &ToneMap) -> Layer {
    let colour = hist
        .colour
        .as_ref()
        .map(|sums| move |i: usize| sums.get(i).map(|v| (v as f64 / 255.0) as f32));
    let counts = &hist.counts;
    let white = white_point(hist);
    tone_map_cells(
        hist.width,
        hist.height,
        |i| counts[i] as f32,
        colour,
        ss,
        tone,
        white,
    )
}

/// Tone-maps a `width` x `height` raster of real hit counts (and summed colours) rendered at
/// `ss` x `ss` supersampling.
fn tone_map_cells(
    width: u32,
    height: u32,
    count: impl Fn(usize) -> f32 + Sync,
    sums: Option<impl Fn(usize) -> [f32; 3] + Sync>,
    ss: u32,
    tone: &ToneMap,
    white: u32,
) -> Layer {
    let lut_len = (white as usize + 2).min(MAX_LUT);
    let lut: Vec<f32> = (0..lut_len as u32)
        .map(|c| brightness(tone, white, c))
        .collect();
    let tone_of = |c: f32| {
        let whole = c as usize;
        if whole as f32 == c && whole < lut.len() {
            lut[whole]
        } else {
            brightness_real(tone, white, f64::from(c))
        }
    };
    let ss = ss.max(1) as usize;
    let (w, h) = (width as usize / ss, height as usize / ss);
    let stride = width as usize;
    let norm = 1.0 / (ss * ss) as f32;
    let mut alpha = vec![0f32; w * h];
    let mut colour = sums.as_ref().map(|_| vec![[0f32; 3]; w * h]);
    if w == 0 || h == 0 {
        return Layer { alpha, colour };
    }
    // One output row: its brightness and, with colour, its mean colours.
    let row = |y: usize, alpha: &mut [f32], mut colour: Option<&mut [[f32; 3]]>| {
        for x in 0..w {
            let (mut b_sum, mut c_sum) = (0f32, [0f32; 3]);
            for sy in 0..ss {
                // Row by row, as `tone_map` adds them: the same rounding.
                let mut row = 0f32;
                for sx in 0..ss {
                    let i = (y * ss + sy) * stride + x * ss + sx;
                    let c = count(i);
                    let b = tone_of(c);
                    row += b;
                    if let Some(sums) = &sums {
                        if b > 0.0 {
                            let k = b / c;
                            let s = sums(i);
                            for ch in 0..3 {
                                c_sum[ch] += k * s[ch];
                            }
                        }
                    }
                }
                b_sum += row;
            }
            alpha[x] = if ss == 1 { b_sum } else { b_sum * norm };
            if let Some(out) = colour.as_mut() {
                if b_sum > 0.0 {
                    out[x] = c_sum.map(|v| (v / b_sum).clamp(0.0, 1.0));
                }
            }
        }
    };
    match colour.as_mut() {
        Some(colour) => alpha
            .par_chunks_mut(w)
            .zip(colour.par_chunks_mut(w))
            .enumerate()
            .for_each(|(y, (a, c))| row(y, a, Some(c))),
        None => alpha
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(y, a)| row(y, a, None)),
    }
    Layer { alpha, colour }
}

/// Tone-maps a histogram rendered at `ss` x `ss` supersampling into brightness values of the
/// output raster (`width / ss` x `height / ss`), each the mean of its subpixels' brightness.
pub fn tone_map(hist: &Histogram, ss: u32, tone: &ToneMap) -> Vec<f32> {
    let white = white_point(hist);
    let lut_len = (white as usize + 2).min(MAX_LUT);
    let lut: Vec<f32> = (0..lut_len as u32)
        .map(|c| brightness(tone, white, c))
        .collect();
    let ss = ss.max(1) as usize;
    let (w, h) = (hist.width as usize / ss, hist.height as usize / ss);
    let stride = hist.width as usize;
    let tone_of = |c: u32| match lut.get(c as usize) {
        Some(&v) => v,
        None => brightness(tone, white, c),
    };
    if ss == 1 {
        return hist.counts.par_iter().map(|&c| tone_of(c)).collect();
    }
    let norm = 1.0 / (ss * ss) as f32;
    let mut out = vec![0f32; w * h];
    if w == 0 {
        return out;
    }
    out.par_chunks_exact_mut(w)
        .enumerate()
        .for_each(|(y, out_row)| {
            for sy in 0..ss {
                let row = &hist.counts[(y * ss + sy) * stride..][..w * ss];
                for (o, cell) in out_row.iter_mut().zip(row.chunks_exact(ss)) {
                    *o += cell.iter().map(|&c| tone_of(c)).sum::<f32>();
                }
            }
            for o in out_row.iter_mut() {
                *o *= norm;
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hist(counts: Vec<u32>, w: u32, h: u32) -> Histogram {
        Histogram::from_counts(w, h, counts)
    }

    #[test]
    fn whole_densities_match_the_integer_tone_map() {
        let counts: Vec<u32> = (0..64).map(|i| (i * i) % 37).collect();
        let h = hist(counts, 8, 8);
        for tone in [ToneMap::Points, ToneMap::default()] {
            let ints = tone_map(&h, 2, &tone);
            let layer = tone_map_density(&Density::from_histogram(&h), 2, &tone, white_point(&h));
            assert_eq!(ints, layer.alpha);
            assert!(layer.colour.is_none());
        }
    }

    #[test]
    fn a_colour_histogram_tones_as_its_density_does() {
        let (w, h) = (8u32, 6u32);
        let counts: Vec<u32> = (0..w * h).map(|i| (i * 7) % 11 + (i % 5) * 300).collect();
        let mut sums = super::super::ColourSums::zeroed((w * h) as usize);
        for (i, &c) in counts.iter().enumerate() {
            let c = u64::from(c);
            sums.add(
                i,
                [c, c * (i as u64 % 256), c * 17 % (255 * c + 1), c * 255],
            );
        }
        let hist = Histogram {
            width: w,
            height: h,
            counts,
            colour: Some(sums),
        };
        for ss in [1, 2] {
            for tone in [ToneMap::Points, ToneMap::default()] {
                let direct = tone_map_histogram(&hist, ss, &tone);
                let density = Density::from_histogram(&hist);
                let via = tone_map_density(&density, ss, &tone, white_point(&hist));
                assert_eq!(direct, via);
                assert!(direct.colour.is_some_and(|c| c.iter().any(|v| v[0] > 0.0)));
            }
        }
    }

    #[test]
    fn points_is_binary_and_supersampling_averages() {
        let h = hist(vec![0, 5, 0, 0, 1, 1, 1, 1], 4, 2);
        assert_eq!(
            tone_map(&h, 1, &ToneMap::Points),
            vec![0., 1., 0., 0., 1., 1., 1., 1.]
        );
        assert_eq!(tone_map(&h, 2, &ToneMap::Points), vec![0.75, 0.5]);
    }

    #[test]
    fn density_starts_dim_and_saturates() {
        let tone = ToneMap::Density {
            floor: 0.25,
            saturation: Some(5),
        };
        let h = hist(vec![0, 1, 3, 5, 50], 5, 1);
        let v = tone_map(&h, 1, &tone);
        assert_eq!(v[0], 0.0);
        assert!((v[1] - 0.25).abs() < 1e-6);
        assert!((v[2] - 0.625).abs() < 1e-6);
        assert_eq!(v[3], 1.0);
        assert_eq!(v[4], 1.0);
    }

    #[test]
    fn log_is_monotone_and_reaches_one_at_white_point() {
        let counts: Vec<u32> = (0..1000).collect();
        let h = hist(counts, 1000, 1);
        let v = tone_map(&h, 1, &ToneMap::default());
        assert!(v.windows(2).all(|p| p[0] <= p[1]));
        assert_eq!(*v.last().unwrap(), 1.0);
        assert!(v[1] > 0.0 && v[1] < 0.5);
    }

    #[test]
    fn white_point_ignores_unhit_pixels() {
        let mut counts = vec![0u32; 1000];
        counts[0] = 7;
        assert_eq!(white_point(&hist(counts, 1000, 1)), 7);
        // Counts beyond the counting table are ranked too.
        let mut counts: Vec<u32> = (1..=1000).collect();
        counts[999] = 5_000_000;
        counts[998] = 4_000_000;
        assert_eq!(white_point(&hist(counts.clone(), 1000, 1)), 995);
        for c in counts.iter_mut() {
            *c += 100_000;
        }
        assert_eq!(white_point(&hist(counts, 1000, 1)), 100_995);
        assert_eq!(white_point(&hist(vec![0; 4], 2, 2)), 1);
    }
}

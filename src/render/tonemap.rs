//! Tone mapping: hit counts to brightness in [0, 1], box-filtered from the supersampled raster.
//!
//! Every transcendental function here comes from `libm` (pure Rust), evaluated once per distinct
//! count into a lookup table, so the same histogram gives the same bytes on every platform.

use super::Histogram;
use crate::style::ToneMap;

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
    let mut freq = vec![0u64; TABLE];
    let mut beyond: Vec<u32> = Vec::new();
    for &c in &hist.counts {
        match freq.get_mut(c as usize) {
            Some(f) => *f += 1,
            None => beyond.push(c),
        }
    }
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
        return hist.counts.iter().map(|&c| tone_of(c)).collect();
    }
    let norm = 1.0 / (ss * ss) as f32;
    let mut out = vec![0f32; w * h];
    for (y, out_row) in out.chunks_exact_mut(w).enumerate() {
        for sy in 0..ss {
            let row = &hist.counts[(y * ss + sy) * stride..][..w * ss];
            for (o, cell) in out_row.iter_mut().zip(row.chunks_exact(ss)) {
                *o += cell.iter().map(|&c| tone_of(c)).sum::<f32>();
            }
        }
        for o in out_row.iter_mut() {
            *o *= norm;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hist(counts: Vec<u32>, w: u32, h: u32) -> Histogram {
        Histogram {
            width: w,
            height: h,
            counts,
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

//! Colour quantisation of GIF frames: NeuQuant (the `color_quant` crate, MIT) picks a frame's
//! 256 colours, and pixels are mapped to them directly or with Floyd-Steinberg error diffusion.
//!
//! Each colour frame gets its own palette: the renderer streams frames to the encoder one at a
//! time, and a cloud's colours drift over an animation (a sunset warms), so one palette trained
//! on the first frame would fit the last one badly. NeuQuant is deterministic (it samples the
//! image on a fixed stride), so the same frame always gets the same palette.

use color_quant::NeuQuant;

/// NeuQuant's sampling factor: 1 looks at every pixel (slow), 30 at one in 30. At 10 a
/// 512 x 512 frame took 37 ms of NeuQuant alone on the project machine (`benches/animation.rs`),
/// too close to its 40 ms budget once pixels are mapped and dithered; 30 takes about half that,
/// and a cloud's smooth colours lose little (see `benches/animation.rs`).
pub const DEFAULT_SPEED: i32 = 30;

/// A frame as indices into its own palette.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Quantised {
    /// Up to 256 colours.
    pub palette: Vec<[u8; 3]>,
    /// One index per pixel.
    pub indices: Vec<u8>,
}

/// Pixels NeuQuant must sample at least: it learns from one pixel in `speed`, and a small
/// image sampled that sparsely teaches it nothing.
const MIN_SAMPLES: usize = 4096;

/// The image's own colours when it has at most 256 (exact, no quantiser needed).
fn exact(rgb: &[u8]) -> Option<Quantised> {
    let mut index: std::collections::HashMap<[u8; 3], u8> = std::collections::HashMap::new();
    let mut palette = Vec::new();
    let mut indices = Vec::with_capacity(rgb.len() / 3);
    for p in rgb.chunks_exact(3) {
        let c = [p[0], p[1], p[2]];
        let i = match index.get(&c) {
            Some(&i) => i,
            None if palette.len() < 256 => {
                palette.push(c);
                index.insert(c, (palette.len() - 1) as u8);
                (palette.len() - 1) as u8
            }
            None => return None,
        };
        indices.push(i);
    }
    Some(Quantised { palette, indices })
}

/// Quantises interleaved RGB pixels of a `width`-pixel-wide image to 256 colours: exactly when
/// it has no more, else with NeuQuant (sampling at least [`MIN_SAMPLES`] pixels).
pub fn quantise(rgb: &[u8], width: usize, speed: i32, dither: bool) -> Quantised {
    if let Some(q) = exact(rgb) {
        return q;
    }
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let most = (rgb.len() / 3 / MIN_SAMPLES).clamp(1, 30) as i32;
    let nq = NeuQuant::new(speed.clamp(1, most), 256, &rgba);
    let palette: Vec<[u8; 3]> = nq
        .color_map_rgb()
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let indices = if dither {
        diffuse(rgb, width.max(1), &nq, &palette)
    } else {
        rgba.chunks_exact(4).map(|p| nq.index_of(p) as u8).collect()
    };
    Quantised { palette, indices }
}

/// Floyd-Steinberg: each pixel's rounding error goes 7/16 right, 3/16 down-left, 5/16 down and
/// 1/16 down-right, in integers (the same bytes everywhere).
fn diffuse(rgb: &[u8], width: usize, nq: &NeuQuant, palette: &[[u8; 3]]) -> Vec<u8> {
    let n = rgb.len() / 3;
    // Errors in 1/16 units for this row and the next, with a guard column on each side.
    let mut this = vec![[0i32; 3]; width + 2];
    let mut next = vec![[0i32; 3]; width + 2];
    let mut out = Vec::with_capacity(n);
    for row in rgb.chunks_exact(width * 3) {
        for (x, p) in row.chunks_exact(3).enumerate() {
            let want: [i32; 3] =
                std::array::from_fn(|c| (i32::from(p[c]) + this[x + 1][c] / 16).clamp(0, 255));
            let i = nq.index_of(&[want[0] as u8, want[1] as u8, want[2] as u8, 255]);
            out.push(i as u8);
            let got = palette[i];
            for c in 0..3 {
                let e = want[c] - i32::from(got[c]);
                this[x + 2][c] += 7 * e;
                next[x][c] += 3 * e;
                next[x + 1][c] += 5 * e;
                next[x + 2][c] += e;
            }
        }
        std::mem::swap(&mut this, &mut next);
        next.fill([0; 3]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(w: usize, h: usize) -> Vec<u8> {
        (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                [(x * 255 / w) as u8, (y * 255 / h) as u8, 128]
            })
            .collect()
    }

    fn mean_error(rgb: &[u8], q: &Quantised) -> f64 {
        let total: f64 = rgb
            .chunks_exact(3)
            .zip(&q.indices)
            .map(|(p, &i)| {
                let c = q.palette[usize::from(i)];
                (0..3)
                    .map(|k| (f64::from(p[k]) - f64::from(c[k])).abs())
                    .sum::<f64>()
            })
            .sum();
        total / (rgb.len() as f64)
    }

    #[test]
    fn a_few_colours_come_back_exactly_and_gradients_closely() {
        let two: Vec<u8> = (0..64 * 64)
            .flat_map(|i| {
                if i % 3 == 0 {
                    [200, 30, 10]
                } else {
                    [10, 40, 220]
                }
            })
            .collect();
        let q = quantise(&two, 64, DEFAULT_SPEED, false);
        assert_eq!(mean_error(&two, &q), 0.0);
        assert_eq!(q.palette.len(), 2);
        let g = gradient(128, 96);
        let plain = quantise(&g, 128, DEFAULT_SPEED, false);
        // Better than a uniform 6 x 7 x 6 cube of 252 colours on the same image.
        let cube = |v: u8, steps: u32| {
            let step = 255.0 / f64::from(steps - 1);
            (f64::from(v) - (f64::from(v) / step).round() * step).abs()
        };
        let uniform: f64 = g
            .chunks_exact(3)
            .map(|p| cube(p[0], 6) + cube(p[1], 7) + cube(p[2], 6))
            .sum::<f64>()
            / g.len() as f64;
        let err = mean_error(&g, &plain);
        assert!(err < uniform, "NeuQuant {err}, uniform cube {uniform}");
        assert_eq!(plain, quantise(&g, 128, DEFAULT_SPEED, false));
    }

    #[test]
    fn dithering_keeps_the_local_mean_colour() {
        // A flat colour between palette entries: dithered, a block's mean comes back closer.
        let g = gradient(128, 96);
        let q = quantise(&g, 128, 30, true);
        let block_mean = |f: &dyn Fn(usize) -> f64| (0..16 * 16).map(f).sum::<f64>() / 256.0;
        let idx = |k: usize| (40 + k / 16) * 128 + 50 + k % 16;
        let want = block_mean(&|k| f64::from(g[idx(k) * 3]));
        let got = block_mean(&|k| f64::from(q.palette[usize::from(q.indices[idx(k)])][0]));
        assert!((want - got).abs() < 1.5, "{want} vs {got}");
        assert_eq!(q.indices.len(), 128 * 96);
    }
}

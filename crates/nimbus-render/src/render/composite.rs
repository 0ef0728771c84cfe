//! Compositing a tone-mapped layer (brightness and mean linear colour per pixel) over the
//! background into an image.
//!
//! A pixel of brightness b and mean colour m is shown as the colour P(m) at opacity b:
//! `background + b x (P - background)` in sRGB bytes, rounded exactly as the grey ramp of
//! [`super::ramp`] rounds, so a cloud whose every point has the foreground colour gets the
//! pixels it always had. With V = sRGB(m), the mean colour as displayed, P is the vibrancy mix
//! (flam3's) of two readings of the log tone map:
//!
//! - vibrancy 1: the colour is scaled as a whole by the brightness, P = V: saturated colours
//!   stay saturated however dim;
//! - vibrancy 0: the gamma is applied to each premultiplied channel, (x V)^(1/gamma) =
//!   b V^(1/gamma), so P = V^(1/gamma): dim channels are lifted and colours wash out towards
//!   white as in a gamma-per-channel render;
//! - in between, P = v V + (1 - v) V^(1/gamma).
//!
//! `points` and `density` tones use P = sRGB(m). Transparent output stores P as straight
//! (not premultiplied) colour with alpha b; 16-bit output keeps 16 bits of the same values.

use rayon::prelude::*;

use nimbus_base::pixmap::{Image, Samples, ramp};
use nimbus_base::style::{Rgb, linear_to_srgb};

/// How a layer becomes an image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// Brightness 0.
    pub(crate) background: Rgb,
    /// The colour of pixels that carry none (mono clouds, unlit transparent pixels).
    pub(crate) foreground: Rgb,
    /// The vibrancy in [0, 1].
    pub(crate) vibrancy: f64,
    /// The log tone map's gamma, when the vibrancy applies (`None` for other tones).
    pub(crate) gamma: Option<f64>,
    /// RGBA (grey-alpha) PNG samples.
    pub(crate) transparent: bool,
    /// Bits per PNG channel.
    pub(crate) depth: u8,
}

impl Look {
    /// P of a linear channel value, in [0, 1].
    fn display(&self, m: f64) -> f64 {
        let vivid = linear_to_srgb(m);
        match self.gamma {
            Some(g) if self.vibrancy < 1.0 => {
                let washed = libm::pow(vivid, 1.0 / g);
                self.vibrancy * vivid + (1.0 - self.vibrancy) * washed
            }
            _ => vivid,
        }
    }

    /// The foreground as it is displayed: the foreground itself at vibrancy 1.
    pub fn displayed_foreground(&self) -> Rgb {
        let lin = self.foreground.to_linear();
        if self.gamma.is_none() || self.vibrancy >= 1.0 {
            return self.foreground;
        }
        Rgb(lin.map(|m| (self.display(m) * 255.0 + 0.5) as u8))
    }

    /// Whether the PNG needs samples other than the opaque 8-bit composite.
    pub fn needs_samples(&self) -> bool {
        self.transparent || self.depth == 16
    }
}

/// Entries of the table that maps a linear channel value to its displayed value.
const TABLE: usize = 4096;

/// Composites `alpha` (brightness) with `colour` (mean linear colour per pixel; `None`: every
/// pixel has the foreground colour) into a `width` x `height` image.
pub fn composite(
    alpha: &[f32],
    colour: Option<&[[f32; 3]]>,
    width: u32,
    height: u32,
    look: &Look,
) -> Image {
    let fg = look.displayed_foreground();
    let Some(colour) = colour else {
        let mut image = Image::from_values(alpha, width, height, look.background, fg);
        if look.needs_samples() {
            let fg_lin = fg.0.map(|c| f32::from(c) / 255.0);
            image.set_png(samples(alpha, None, fg_lin, look));
        }
        return image;
    };
    // Displayed values on a grid of linear values, interpolated: P costs two lookups.
    let table: Vec<f32> = (0..=TABLE)
        .map(|i| look.display(i as f64 / TABLE as f64) as f32)
        .collect();
    let display = |m: f32| {
        let x = m.clamp(0.0, 1.0) * TABLE as f32;
        let i = (x as usize).min(TABLE - 1);
        let f = x - i as f32;
        table[i] + f * (table[i + 1] - table[i])
    };
    // Pixel by pixel on the current rayon pool (the frame's): each byte as one pass makes it.
    let shown: Vec<[f32; 3]> = colour.par_iter().map(|c| c.map(display)).collect();
    let bg = look.background.0.map(i32::from);
    let mut data = vec![0u8; alpha.len() * 3];
    data.par_chunks_exact_mut(3)
        .zip(alpha.par_iter().zip(&shown))
        .for_each(|(out, (&a, p))| {
            let level = (a.clamp(0.0, 1.0) * 255.0 + 0.5) as i32;
            for ch in 0..3 {
                let f = (p[ch] * 255.0 + 0.5) as i32;
                let b = bg[ch];
                // The rounding of `ramp`: the same bytes as a grey cloud of that colour.
                out[ch] = (b + ((f - b) * level + if f >= b { 127 } else { -127 }) / 255) as u8;
            }
        });
    let fg_lin = fg.0.map(|c| f32::from(c) / 255.0);
    let mut image = Image::rgb(width, height, data);
    if look.needs_samples() {
        image.set_png(samples(alpha, Some(&shown), fg_lin, look));
    }
    image
}

/// The PNG samples of a layer whose displayed colours (sRGB values in [0, 1]) are `shown`, or
/// `fg` everywhere.
fn samples(alpha: &[f32], shown: Option<&[[f32; 3]]>, fg: [f32; 3], look: &Look) -> Samples {
    let max = if look.depth == 16 { 65535.0 } else { 255.0 };
    let q = |v: f32| (v.clamp(0.0, 1.0) * max + 0.5) as u16;
    let grey = shown.is_none() && fg[0] == fg[1] && fg[1] == fg[2] && look.background.is_grey();
    let bg = look.background.0.map(|c| f32::from(c) / 255.0);
    let colour_channels = if grey { 1 } else { 3 };
    let channels = colour_channels + usize::from(look.transparent);
    let mut data = Vec::with_capacity(alpha.len() * channels);
    for (i, &a) in alpha.iter().enumerate() {
        let p = shown.map_or(fg, |s| s[i]);
        let a = a.clamp(0.0, 1.0);
        for ch in 0..colour_channels {
            if look.transparent {
                // Straight alpha: unlit pixels carry the foreground, not black.
                data.push(q(if a > 0.0 { p[ch] } else { fg[ch] }));
            } else {
                data.push(q(bg[ch] + a * (p[ch] - bg[ch])));
            }
        }
        if look.transparent {
            data.push(q(a));
        }
    }
    Samples {
        channels,
        bits: look.depth,
        data,
    }
}

/// The 256-colour ramp a mono frame of this look indexes.
pub fn mono_palette(look: &Look) -> Vec<Rgb> {
    ramp(look.background, look.displayed_foreground())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn look() -> Look {
        Look {
            background: Rgb([10, 20, 30]),
            foreground: Rgb::WHITE,
            vibrancy: 1.0,
            gamma: Some(2.2),
            transparent: false,
            depth: 8,
        }
    }

    #[test]
    fn a_cloud_of_the_foreground_colour_keeps_the_grey_ramp_bytes() {
        let alpha: Vec<f32> = (0..=255).map(|l| l as f32 / 255.0).collect();
        let fg = Rgb([200, 120, 40]);
        let l = Look {
            foreground: fg,
            ..look()
        };
        let mono = composite(&alpha, None, 256, 1, &l);
        let lin = fg.to_linear().map(|v| v as f32);
        let colour = vec![lin; 256];
        let coloured = composite(&alpha, Some(&colour), 256, 1, &l);
        assert_eq!(mono.data(), coloured.data());
        assert!(coloured.indexed().is_none() && mono.indexed().is_some());
    }

    #[test]
    fn vibrancy_zero_washes_colours_out_and_one_keeps_them() {
        let red = [[0.5f32, 0.02, 0.02]];
        let vivid = composite(&[1.0], Some(&red), 1, 1, &look());
        let washed = composite(
            &[1.0],
            Some(&red),
            1,
            1,
            &Look {
                vibrancy: 0.0,
                ..look()
            },
        );
        assert_eq!(vivid.data(), Rgb::from_linear([0.5, 0.02, 0.02]).0.to_vec());
        // Gamma per channel lifts the dim channels far more than the sRGB curve does.
        assert!(
            washed.data()[1] > vivid.data()[1] + 20,
            "{washed:?} {vivid:?}"
        );
    }

    #[test]
    fn transparent_and_sixteen_bit_samples() {
        let l = Look {
            transparent: true,
            depth: 16,
            ..look()
        };
        let img = composite(&[0.0, 0.5, 1.0], Some(&[[1.0, 0.0, 0.0]; 3]), 3, 1, &l);
        let s = img.png().unwrap();
        assert_eq!((s.channels, s.bits), (4, 16));
        // Straight alpha: the colour is red at every opacity, alpha is the brightness.
        assert_eq!(&s.data[4..8], &[65535, 0, 0, 32768]);
        assert_eq!(s.data[3], 0);
        let grey = composite(
            &[0.5],
            None,
            1,
            1,
            &Look {
                depth: 8,
                background: Rgb::BLACK,
                ..l
            },
        );
        let s = grey.png().unwrap();
        assert_eq!((s.channels, s.data.clone()), (2, vec![255, 128]));
        assert_eq!(s.bytes(), vec![255, 128]);
    }
}

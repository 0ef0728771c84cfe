//! The 8-bit images the renderers produce and the encoders write.

use crate::style::Rgb;

/// An 8-bit image, grey (1 channel) or RGB (3 channels), row-major, top row first.
///
/// Images made from brightness values also keep each pixel's level (0..=255) and the 256-colour
/// ramp from background to foreground that the levels index, so a GIF frame uses exactly the
/// colours of the PNG with no quantization.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    width: u32,
    /// Height in pixels.
    height: u32,
    /// 1 (grey) or 3 (RGB).
    channels: usize,
    /// Interleaved pixel bytes.
    data: Vec<u8>,
    /// Per-pixel level and its palette, when the image is a brightness ramp.
    indexed: Option<Indexed>,
    /// The PNG's samples when they are not `data` (RGBA / grey-alpha or 16 bits per channel);
    /// `data` then stays the opaque 8-bit composite that GIFs and storyboards use.
    png: Option<Samples>,
}

/// PNG samples: 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA) interleaved channels of 8 or
/// 16 bits (8-bit samples are stored in the low byte).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Samples {
    /// Channels per pixel.
    pub channels: usize,
    /// 8 or 16.
    pub bits: u8,
    /// Interleaved samples.
    pub data: Vec<u16>,
}

impl Samples {
    /// The samples as PNG bytes: big-endian for 16 bits (as PNG stores them), one byte each
    /// for 8 bits.
    pub fn bytes(&self) -> Vec<u8> {
        if self.bits == 16 {
            self.data.iter().flat_map(|v| v.to_be_bytes()).collect()
        } else {
            self.data.iter().map(|&v| v as u8).collect()
        }
    }
}

/// Pixels as indices into a 256-colour palette.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Indexed {
    /// One palette index per pixel.
    levels: Vec<u8>,
    /// 256 colours.
    palette: Vec<Rgb>,
}

impl Indexed {
    /// One palette index per pixel.
    #[must_use]
    pub fn levels(&self) -> &[u8] {
        &self.levels
    }

    /// The 256 colours the levels index.
    #[must_use]
    pub fn palette(&self) -> &[Rgb] {
        &self.palette
    }
}

/// The ramp from `bg` (level 0) to `fg` (level 255).
pub fn ramp(bg: Rgb, fg: Rgb) -> Vec<Rgb> {
    (0..=255u32)
        .map(|l| {
            Rgb(std::array::from_fn(|c| {
                let (b, f) = (i32::from(bg.0[c]), i32::from(fg.0[c]));
                // Integer rounding: the same bytes on every platform.
                (b + ((f - b) * l as i32 + if f >= b { 127 } else { -127 }) / 255) as u8
            }))
        })
        .collect()
}

impl Image {
    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// 1 (grey) or 3 (RGB).
    #[must_use]
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Interleaved pixel bytes, `width × height × channels` of them.
    #[must_use]
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The pixel bytes, taken out of the image.
    #[must_use]
    pub fn into_data(self) -> Vec<u8> {
        self.data
    }

    /// The pixel bytes, to draw into (their count stays the image's).
    #[must_use]
    pub fn data_mut(&mut self) -> &mut [u8] {
        &mut self.data
    }

    /// Per-pixel level and its palette, when the image is a brightness ramp.
    #[must_use]
    pub fn indexed(&self) -> Option<&Indexed> {
        self.indexed.as_ref()
    }

    /// The PNG's samples when they are not [`data`](Image::data) (RGBA / grey-alpha or 16 bits
    /// per channel); `data` then stays the opaque 8-bit composite that GIFs and storyboards use.
    #[must_use]
    pub fn png(&self) -> Option<&Samples> {
        self.png.as_ref()
    }

    /// Sets the PNG's samples (see [`png`](Image::png)).
    pub fn set_png(&mut self, samples: Samples) {
        self.png = Some(samples);
    }

    /// An RGB image from interleaved bytes (`width × height × 3`), not indexed.
    ///
    /// # Panics
    /// In debug builds, when the byte count does not match the size.
    pub fn rgb(width: u32, height: u32, data: Vec<u8>) -> Image {
        debug_assert_eq!(data.len(), width as usize * height as usize * 3);
        Image {
            width,
            height,
            channels: 3,
            data,
            indexed: None,
            png: None,
        }
    }

    /// The colour of pixel (x, y) (grey images give three equal channels).
    ///
    /// # Panics
    /// When the pixel is outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y as usize * self.width as usize + x as usize) * self.channels;
        if self.channels == 1 {
            [self.data[i]; 3]
        } else {
            [self.data[i], self.data[i + 1], self.data[i + 2]]
        }
    }

    /// Colours a brightness map: 0 is `background`, 1 is `foreground`, linear in between
    /// (quantized to 256 levels). The image is grey when both colours are.
    pub fn from_values(
        values: &[f32],
        width: u32,
        height: u32,
        background: Rgb,
        foreground: Rgb,
    ) -> Image {
        let levels: Vec<u8> = values
            .iter()
            .map(|&v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
            .collect();
        Image::from_levels(levels, width, height, ramp(background, foreground))
    }

    /// An image from palette indices.
    pub fn from_levels(levels: Vec<u8>, width: u32, height: u32, palette: Vec<Rgb>) -> Image {
        let grey = palette.iter().all(Rgb::is_grey);
        let channels = if grey { 1 } else { 3 };
        // In parallel (on the caller's rayon pool): a 4096² frame has 16 M pixels, and this
        // pass was one of the serial tails of a two-thread render. The bytes do not depend on
        // how the pixels are split.
        use rayon::prelude::*;
        let data = if grey {
            let lut: Vec<u8> = palette.iter().map(|c| c.0[0]).collect();
            levels.par_iter().map(|&l| lut[usize::from(l)]).collect()
        } else {
            let mut data = vec![0u8; levels.len() * 3];
            data.par_chunks_mut(3)
                .zip(levels.par_iter())
                .for_each(|(px, &l)| px.copy_from_slice(&palette[usize::from(l)].0));
            data
        };
        Image {
            width,
            height,
            channels,
            data,
            indexed: Some(Indexed { levels, palette }),
            png: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_become_grey_or_rgb() {
        let g = Image::from_values(&[0.0, 0.5, 1.0], 3, 1, Rgb::BLACK, Rgb::WHITE);
        assert_eq!((g.channels, g.data.clone()), (1, vec![0, 128, 255]));
        let c = Image::from_values(&[1.0, 0.0], 2, 1, Rgb([0, 0, 64]), Rgb([255, 200, 0]));
        assert_eq!((c.channels, c.data), (3, vec![255, 200, 0, 0, 0, 64]));
        let r = ramp(Rgb([10, 200, 0]), Rgb([20, 100, 255]));
        assert_eq!((r[0], r[255]), (Rgb([10, 200, 0]), Rgb([20, 100, 255])));
    }

    #[test]
    fn levels_become_their_palette_colours_pixel_by_pixel() {
        // Enough pixels for the parallel pass to split them.
        let levels: Vec<u8> = (0..300_007u32).map(|i| (i * 7919 % 256) as u8).collect();
        let colour = ramp(Rgb([10, 200, 0]), Rgb([20, 100, 255]));
        let c = Image::from_levels(levels.clone(), 300_007, 1, colour.clone());
        let want: Vec<u8> = levels
            .iter()
            .flat_map(|&l| colour[usize::from(l)].0)
            .collect();
        assert_eq!((c.channels, &c.data), (3, &want));
        let grey = ramp(Rgb([30, 30, 30]), Rgb::WHITE);
        let g = Image::from_levels(levels.clone(), 300_007, 1, grey.clone());
        let want: Vec<u8> = levels.iter().map(|&l| grey[usize::from(l)].0[0]).collect();
        assert_eq!((g.channels, &g.data), (1, &want));
    }
}

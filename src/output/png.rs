//! PNG encoding through `image`, with the two compression presets nimbus offers.

use std::io::Write;
use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use crate::pixmap::Image;
use crate::{Error, Result};

/// PNG compression preset.
///
/// `Fast` (about 6 ms for a 1024x1024 grey frame here, barely compressed) suits previews; `Small`
/// (png's Balanced level with no filter, about 190 ms and half the size for noisy density
/// images) suits final frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PngCompression {
    /// Fast deflate, adaptive filter.
    #[default]
    Fast,
    /// Balanced deflate, no filter: about 2x smaller on density images.
    Small,
}

/// Pixel layout of a buffer of `channels` channels of `bits` bits.
fn color_type(channels: usize, bits: u8) -> Option<image::ExtendedColorType> {
    use image::ExtendedColorType as C;
    match (channels, bits) {
        (1, 8) => Some(C::L8),
        (2, 8) => Some(C::La8),
        (3, 8) => Some(C::Rgb8),
        (4, 8) => Some(C::Rgba8),
        (1, 16) => Some(C::L16),
        (2, 16) => Some(C::La16),
        (3, 16) => Some(C::Rgb16),
        (4, 16) => Some(C::Rgba16),
        _ => None,
    }
}

/// Encodes a rendered image: its PNG samples when it has them (transparent or 16-bit output),
/// else its 8-bit pixels.
///
/// # Errors
/// As [`encode_png`].
pub fn encode_image(
    w: &mut dyn Write,
    path: &Path,
    image: &Image,
    compression: PngCompression,
) -> Result<()> {
    match &image.png {
        None => encode_png(
            w,
            path,
            &image.data,
            image.width,
            image.height,
            image.channels,
            compression,
        ),
        Some(s) => encode_samples(
            w,
            path,
            &s.bytes(),
            (image.width, image.height),
            (s.channels, s.bits),
            compression,
        ),
    }
}

/// Encodes an 8-bit image with `channels` (1, 3 or 4) interleaved channels into `w`.
///
/// # Errors
/// [`Error::Encode`] (with `path` for the message) when the encoder or the writer fails.
pub fn encode_png(
    w: &mut dyn Write,
    path: &Path,
    pixels: &[u8],
    width: u32,
    height: u32,
    channels: usize,
    compression: PngCompression,
) -> Result<()> {
    encode_samples(w, path, pixels, (width, height), (channels, 8), compression)
}

/// Encodes samples of `layout` = (channels, bits) (16-bit samples in the machine's byte order).
fn encode_samples(
    w: &mut dyn Write,
    path: &Path,
    pixels: &[u8],
    (width, height): (u32, u32),
    (channels, bits): (usize, u8),
    compression: PngCompression,
) -> Result<()> {
    let color = color_type(channels, bits).ok_or_else(|| Error::Encode {
        path: path.to_path_buf(),
        message: format!("unsupported PNG layout: {channels} channels of {bits} bits"),
    })?;
    let (ct, ft) = match compression {
        PngCompression::Fast => (CompressionType::Fast, FilterType::Adaptive),
        PngCompression::Small => (CompressionType::Default, FilterType::NoFilter),
    };
    PngEncoder::new_with_quality(w, ct, ft)
        .write_image(pixels, width, height, color)
        .map_err(|e| Error::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// Writes an 8-bit image to `path` atomically.
///
/// # Errors
/// As [`encode_png`] and [`crate::files::write_atomic`].
pub fn write_png(
    path: &Path,
    pixels: &[u8],
    width: u32,
    height: u32,
    channels: usize,
    compression: PngCompression,
) -> Result<()> {
    crate::files::write_atomic(path, |w| {
        encode_png(w, path, pixels, width, height, channels, compression)
    })
}

/// Writes a rendered image to `path` atomically (see [`encode_image`]).
///
/// # Errors
/// As [`encode_image`] and [`crate::files::write_atomic`].
pub fn write_image(path: &Path, image: &Image, compression: PngCompression) -> Result<()> {
    crate::files::write_atomic(path, |w| encode_image(w, path, image, compression))
}

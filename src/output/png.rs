//! PNG encoding through `image`, with the two compression presets nimbus offers.

use std::io::Write;
use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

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

/// Pixel layout of a buffer handed to [`encode_png`].
fn color_type(channels: usize) -> Option<image::ExtendedColorType> {
    match channels {
        1 => Some(image::ExtendedColorType::L8),
        3 => Some(image::ExtendedColorType::Rgb8),
        4 => Some(image::ExtendedColorType::Rgba8),
        _ => None,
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
    let color = color_type(channels).ok_or_else(|| Error::Encode {
        path: path.to_path_buf(),
        message: format!("unsupported channel count {channels}"),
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

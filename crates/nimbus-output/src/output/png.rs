//! PNG encoding through the `png` crate (which writes text chunks), with the two compression presets nimbus offers.

use std::io::Write;
use std::path::Path;

use nimbus_base::pixmap::Image;
use nimbus_base::{Error, Result};

nimbus_base::names::named_enum!(
    /// PNG compression preset.
    ///
    /// `Fast` (about 6 ms for a 1024x1024 grey frame here, barely compressed) suits previews; `Small`
    /// (png's Balanced level with no filter, about 190 ms and half the size for noisy density
    /// images) suits final frames.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
    pub enum PngCompression("compression") {
        /// Fast deflate, adaptive filter.
        #[default]
        Fast = "fast",
        /// Balanced deflate, no filter: about 2x smaller on density images.
        Small = "small",
    }
);

/// Pixel layout of a buffer of `channels` channels.
fn color_type(channels: usize) -> Option<::png::ColorType> {
    match channels {
        1 => Some(::png::ColorType::Grayscale),
        2 => Some(::png::ColorType::GrayscaleAlpha),
        3 => Some(::png::ColorType::Rgb),
        4 => Some(::png::ColorType::Rgba),
        _ => None,
    }
}

/// Encodes a rendered image: its PNG samples when it has them (transparent or 16-bit output),
/// else its 8-bit pixels, with `text` as `tEXt` chunks.
///
/// # Errors
/// As [`encode_png_with_text`].
pub fn encode_image(
    w: &mut dyn Write,
    path: &Path,
    image: &Image,
    compression: PngCompression,
    text: &[(&str, String)],
) -> Result<()> {
    let samples = image.png().map(|s| s.bytes());
    let png = PngImage {
        pixels: samples.as_deref().unwrap_or(image.data()),
        width: image.width(),
        height: image.height(),
        channels: image.png().map_or(image.channels(), |s| s.channels),
        bits: image.png().map_or(8, |s| s.bits),
    };
    encode_png_with_text(w, path, &png, compression, text)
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
    let image = PngImage {
        pixels,
        width,
        height,
        channels,
        bits: 8,
    };
    encode_png_with_text(w, path, &image, compression, &[])
}

/// An image buffer for [`encode_png_with_text`].
#[derive(Debug, Clone, Copy)]
pub struct PngImage<'a> {
    /// Interleaved samples, row by row (16-bit samples big-endian, as PNG stores them).
    pub pixels: &'a [u8],
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Channels per pixel: 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA).
    pub channels: usize,
    /// Bits per sample: 8 or 16.
    pub bits: u8,
}

/// [`encode_png`] with `tEXt` chunks (keyword, Latin-1 text), written before the pixels, so
/// tools that read metadata (`exiftool`, `identify -verbose`) see them.
///
/// # Errors
/// As [`encode_png`]; also a keyword or text PNG refuses (empty, over 79 bytes, not Latin-1).
pub fn encode_png_with_text(
    w: &mut dyn Write,
    path: &Path,
    image: &PngImage<'_>,
    compression: PngCompression,
    text: &[(&str, String)],
) -> Result<()> {
    let fail = |message: String| Error::Encode {
        path: path.to_path_buf(),
        message,
    };
    let (color, depth) = match (color_type(image.channels), image.bits) {
        (Some(c), 8) => (c, ::png::BitDepth::Eight),
        (Some(c), 16) => (c, ::png::BitDepth::Sixteen),
        _ => {
            return Err(fail(format!(
                "unsupported PNG layout: {} channels of {} bits",
                image.channels, image.bits
            )));
        }
    };
    let mut encoder = ::png::Encoder::new(w, image.width, image.height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    let (level, filter) = match compression {
        PngCompression::Fast => (::png::Compression::Fast, ::png::Filter::Adaptive),
        PngCompression::Small => (::png::Compression::Balanced, ::png::Filter::NoFilter),
    };
    encoder.set_compression(level);
    encoder.set_filter(filter);
    for (keyword, value) in text {
        encoder
            .add_text_chunk((*keyword).to_string(), value.clone())
            .map_err(|e| fail(e.to_string()))?;
    }
    let mut writer = encoder.write_header().map_err(|e| fail(e.to_string()))?;
    writer
        .write_image_data(image.pixels)
        .map_err(|e| fail(e.to_string()))?;
    writer.finish().map_err(|e| fail(e.to_string()))
}

/// Writes an image to `path` atomically: its PNG samples when it has them (see
/// [`encode_image`]).
///
/// # Errors
/// As [`encode_image`] and [`nimbus_base::files::write_atomic`].
pub fn write_png(path: &Path, image: &Image, compression: PngCompression) -> Result<()> {
    nimbus_base::files::write_atomic(path, |w| encode_image(w, path, image, compression, &[]))
}

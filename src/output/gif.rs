//! Looping GIF animations, written atomically: frames of 8-bit indices into one global palette
//! (exact and fast, for images coloured from a colormap) or RGB frames quantized one by one
//! (for arbitrary images such as shaded mesh renders).

use std::io::Write;
use std::path::Path;

use crate::{Error, Result};

/// The pixels of one frame, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GifPixels {
    /// One byte per pixel, an index into [`GifSpec::palette`].
    Indexed(Vec<u8>),
    /// Three bytes per pixel; the encoder picks a palette for the frame.
    Rgb(Vec<u8>),
}

/// One frame and how long it stays on screen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GifFrame {
    /// The pixels.
    pub pixels: GifPixels,
    /// Display time in hundredths of a second.
    pub delay: u16,
}

/// The animation's size, palette and quantizer setting.
#[derive(Debug, Clone, Copy)]
pub struct GifSpec<'a> {
    /// Width in pixels (at most 65535).
    pub width: u32,
    /// Height in pixels (at most 65535).
    pub height: u32,
    /// The global palette (up to 256 colours) that indexed frames refer to.
    pub palette: Option<&'a [[u8; 3]]>,
    /// NeuQuant speed for RGB frames, 1 (best, slow) to 30 (fast); 10 is a fair balance.
    pub rgb_speed: i32,
}

/// Encodes a looping GIF into `w`; `path` names the output in errors. Frames are pulled one
/// at a time, so a caller can render each frame as it is needed.
///
/// # Errors
/// [`Error::Encode`] for a size GIF cannot hold, a frame of the wrong size, an indexed frame
/// without a palette or with an index past it, or a failing writer; any error a frame
/// carries.
pub fn encode_gif<I>(w: &mut dyn Write, path: &Path, spec: &GifSpec<'_>, frames: I) -> Result<usize>
where
    I: IntoIterator<Item = Result<GifFrame>>,
{
    let fail = |message: String| Error::Encode {
        path: path.to_path_buf(),
        message,
    };
    let (Ok(width), Ok(height)) = (u16::try_from(spec.width), u16::try_from(spec.height)) else {
        return Err(fail(format!(
            "{}x{} is larger than GIF allows (65535)",
            spec.width, spec.height
        )));
    };
    if width == 0 || height == 0 {
        return Err(fail("a GIF needs at least one pixel".into()));
    }
    let palette: Vec<u8> = spec
        .palette
        .unwrap_or(&[])
        .iter()
        .flatten()
        .copied()
        .collect();
    if palette.len() > 256 * 3 {
        return Err(fail(format!(
            "{} palette colours; GIF allows 256",
            palette.len() / 3
        )));
    }
    let mut enc = gif::Encoder::new(w, width, height, &palette).map_err(|e| fail(e.to_string()))?;
    enc.set_repeat(gif::Repeat::Infinite)
        .map_err(|e| fail(e.to_string()))?;
    let n_pixels = usize::from(width) * usize::from(height);
    let mut count = 0;
    for frame in frames {
        let frame = frame?;
        let mut out = match &frame.pixels {
            GifPixels::Indexed(px) => {
                if px.len() != n_pixels {
                    return Err(fail(format!(
                        "frame {count} has {} pixels, expected {n_pixels}",
                        px.len()
                    )));
                }
                let colors = palette.len() / 3;
                if let Some(bad) = px.iter().find(|&&i| usize::from(i) >= colors) {
                    return Err(fail(format!(
                        "frame {count} uses index {bad}, the palette has {colors} colours"
                    )));
                }
                gif::Frame::from_indexed_pixels(width, height, px.as_slice(), None)
            }
            GifPixels::Rgb(px) => {
                if px.len() != n_pixels * 3 {
                    return Err(fail(format!(
                        "frame {count} has {} bytes, expected {}",
                        px.len(),
                        n_pixels * 3
                    )));
                }
                gif::Frame::from_rgb_speed(width, height, px, spec.rgb_speed.clamp(1, 30))
            }
        };
        out.delay = frame.delay;
        enc.write_frame(&out).map_err(|e| fail(e.to_string()))?;
        count += 1;
    }
    if count == 0 {
        return Err(fail("an animation needs at least one frame".into()));
    }
    Ok(count)
}

/// Writes a looping GIF to `path` atomically (see [`encode_gif`]); returns the frame count.
///
/// # Errors
/// As [`encode_gif`] and [`super::write_atomic`].
pub fn write_gif<I>(path: &Path, spec: &GifSpec<'_>, frames: I) -> Result<usize>
where
    I: IntoIterator<Item = Result<GifFrame>>,
{
    let mut count = 0;
    super::write_atomic(path, |w| {
        count = encode_gif(w, path, spec, frames)?;
        Ok(())
    })?;
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(bytes: &[u8]) -> Vec<(Vec<u8>, u16)> {
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut d = opts.read_info(bytes).unwrap();
        let mut out = Vec::new();
        while let Some(f) = d.read_next_frame().unwrap() {
            out.push((f.buffer.to_vec(), f.delay));
        }
        out
    }

    #[test]
    fn indexed_frames_round_trip_exactly() {
        let palette = [[0, 0, 0], [255, 0, 0], [0, 0, 255]];
        let spec = GifSpec {
            width: 3,
            height: 2,
            palette: Some(&palette),
            rgb_speed: 10,
        };
        let frames = (0..3u8).map(|k| {
            Ok(GifFrame {
                pixels: GifPixels::Indexed(vec![k % 3, 1, 2, 0, k % 3, 1]),
                delay: 5 + u16::from(k),
            })
        });
        let mut buf = Vec::new();
        assert_eq!(
            encode_gif(&mut buf, Path::new("t.gif"), &spec, frames).unwrap(),
            3
        );
        let back = decode(&buf);
        assert_eq!(back.len(), 3);
        assert_eq!(back[2].1, 7);
        // Frame 1, pixel 0 is index 1: red.
        assert_eq!(&back[1].0[..4], &[255, 0, 0, 255]);
    }

    #[test]
    fn rgb_frames_and_bad_frames() {
        let spec = GifSpec {
            width: 2,
            height: 2,
            palette: None,
            rgb_speed: 10,
        };
        let red = [250, 0, 0].repeat(4);
        let mut buf = Vec::new();
        let one = [Ok(GifFrame {
            pixels: GifPixels::Rgb(red.clone()),
            delay: 4,
        })];
        encode_gif(&mut buf, Path::new("t.gif"), &spec, one).unwrap();
        let px = &decode(&buf)[0].0;
        assert!(px[0] > 200 && px[1] < 30, "{px:?}");
        let short = [Ok(GifFrame {
            pixels: GifPixels::Rgb(red[..9].to_vec()),
            delay: 4,
        })];
        assert!(encode_gif(&mut Vec::new(), Path::new("t.gif"), &spec, short).is_err());
        let no_palette = [Ok(GifFrame {
            pixels: GifPixels::Indexed(vec![0; 4]),
            delay: 4,
        })];
        assert!(encode_gif(&mut Vec::new(), Path::new("t.gif"), &spec, no_palette).is_err());
        let none: [Result<GifFrame>; 0] = [];
        assert!(encode_gif(&mut Vec::new(), Path::new("t.gif"), &spec, none).is_err());
    }
}

//! Looping GIF animations, written atomically: frames of 8-bit indices into one global palette
//! (exact and fast, for images coloured from a colormap) or RGB frames quantized one by one
//! (for arbitrary images such as shaded mesh renders).

use std::io::Write;
use std::path::Path;

use super::quantise::DEFAULT_SPEED;
use nimbus_base::pixmap::Image;
use nimbus_base::style::Rgb;
use nimbus_base::{Error, Result};

/// The pixels of one frame, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GifPixels {
    /// One byte per pixel, an index into [`GifSpec::palette`].
    Indexed(Vec<u8>),
    /// Three bytes per pixel; the encoder picks a palette for the frame.
    Rgb(Vec<u8>),
    /// One byte per pixel, an index into the frame's own palette.
    Local {
        /// The indices.
        indices: Vec<u8>,
        /// Up to 256 colours.
        palette: Vec<[u8; 3]>,
    },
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

/// A looping GIF encoder that checks each frame against the animation's size and palette.
struct FrameWriter<W: Write> {
    enc: gif::Encoder<W>,
    path: std::path::PathBuf,
    width: u16,
    height: u16,
    colors: usize,
    rgb_speed: i32,
    count: usize,
}

impl<W: Write> FrameWriter<W> {
    fn new(w: W, path: &Path, spec: &GifSpec<'_>) -> Result<Self> {
        let fail = |message: String| Error::Encode {
            path: path.to_path_buf(),
            message,
        };
        let (Ok(width), Ok(height)) = (u16::try_from(spec.width), u16::try_from(spec.height))
        else {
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
        let mut enc =
            gif::Encoder::new(w, width, height, &palette).map_err(|e| fail(e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| fail(e.to_string()))?;
        Ok(Self {
            enc,
            path: path.to_path_buf(),
            width,
            height,
            colors: palette.len() / 3,
            rgb_speed: spec.rgb_speed,
            count: 0,
        })
    }

    fn fail(&self, message: String) -> Error {
        Error::Encode {
            path: self.path.clone(),
            message,
        }
    }

    fn push(&mut self, frame: &GifFrame) -> Result<()> {
        let (width, height, count) = (self.width, self.height, self.count);
        let n_pixels = usize::from(width) * usize::from(height);
        let mut out = match &frame.pixels {
            GifPixels::Indexed(px) => {
                if px.len() != n_pixels {
                    return Err(self.fail(format!(
                        "frame {count} has {} pixels, expected {n_pixels}",
                        px.len()
                    )));
                }
                if let Some(bad) = px.iter().find(|&&i| usize::from(i) >= self.colors) {
                    return Err(self.fail(format!(
                        "frame {count} uses index {bad}, the palette has {} colours",
                        self.colors
                    )));
                }
                gif::Frame::from_indexed_pixels(width, height, px.as_slice(), None)
            }
            GifPixels::Rgb(px) => {
                if px.len() != n_pixels * 3 {
                    return Err(self.fail(format!(
                        "frame {count} has {} bytes, expected {}",
                        px.len(),
                        n_pixels * 3
                    )));
                }
                gif::Frame::from_rgb_speed(width, height, px, self.rgb_speed.clamp(1, 30))
            }
            GifPixels::Local { indices, palette } => {
                let bad = indices.len() != n_pixels
                    || palette.len() > 256
                    || indices.iter().any(|&i| usize::from(i) >= palette.len());
                if bad {
                    return Err(self.fail(format!(
                        "frame {count}: {} indices into {} colours do not fit {n_pixels} pixels",
                        indices.len(),
                        palette.len()
                    )));
                }
                let flat: Vec<u8> = palette.iter().flatten().copied().collect();
                gif::Frame::from_palette_pixels(width, height, indices.as_slice(), flat, None)
            }
        };
        out.delay = frame.delay;
        self.enc
            .write_frame(&out)
            .map_err(|e| self.fail(e.to_string()))?;
        self.count += 1;
        Ok(())
    }

    /// Writes the trailer and returns the writer.
    fn finish(self) -> Result<W> {
        if self.count == 0 {
            return Err(self.fail("an animation needs at least one frame".into()));
        }
        let path = self.path.clone();
        self.enc.into_inner().map_err(|e| Error::Encode {
            path,
            message: e.to_string(),
        })
    }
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
    let mut writer = FrameWriter::new(w, path, spec)?;
    for frame in frames {
        writer.push(&frame?)?;
    }
    let count = writer.count;
    writer.finish()?;
    Ok(count)
}

/// Writes a looping GIF to `path` atomically (see [`encode_gif`]); returns the frame count.
///
/// # Errors
/// As [`encode_gif`] and [`nimbus_base::files::write_atomic`].
pub fn write_gif<I>(path: &Path, spec: &GifSpec<'_>, frames: I) -> Result<usize>
where
    I: IntoIterator<Item = Result<GifFrame>>,
{
    let mut count = 0;
    nimbus_base::files::write_atomic(path, |w| {
        count = encode_gif(w, path, spec, frames)?;
        Ok(())
    })?;
    Ok(count)
}

/// The fastest frame rate a GIF plays as it is: a frame for 2 hundredths of a second (browsers
/// play shorter delays as 10).
pub const GIF_MAX_FPS: f64 = 50.0;
/// The slowest: a frame for 65535 hundredths of a second, the largest delay a GIF stores.
pub const GIF_MIN_FPS: f64 = 100.0 / 65535.0;

/// Why a GIF cannot play `fps` as it is (it plays [`GIF_MAX_FPS`] or [`GIF_MIN_FPS`]
/// instead), or `None` when it can.
pub fn gif_fps_problem(fps: f64) -> Option<String> {
    if fps > GIF_MAX_FPS {
        Some(format!(
            "a GIF shows a frame for at least 2 hundredths of a second: {fps} fps plays at \
             {GIF_MAX_FPS} fps"
        ))
    } else if fps < GIF_MIN_FPS {
        Some(format!(
            "a GIF shows a frame for at most 655.35 s: {fps} fps plays at {GIF_MIN_FPS:.5} fps"
        ))
    } else {
        None
    }
}

/// The GIF delays of `frames` frames at `fps`, in hundredths of a second.
///
/// GIF delays are whole centiseconds, so the rounding error is carried from frame to frame
/// (30 fps gives 3, 3, 4, 3, 3, 4, ...: the animation keeps its length), and no delay is below
/// 2 because browsers play 0 and 1 as 10. Above 50 fps the animation therefore plays slower
/// than real time.
pub fn gif_delays(fps: f64, frames: usize) -> Vec<u16> {
    let per_frame = 100.0 / fps;
    let mut elapsed = 0.0f64;
    let mut shown: u64 = 0;
    (0..frames)
        .map(|_| {
            elapsed += per_frame;
            // Whole centiseconds reached so far (the epsilon absorbs 3 x 33.33... = 99.99...).
            let target = (elapsed + 1e-9).floor().max(0.0) as u64;
            let d = target.saturating_sub(shown).max(2).min(u64::from(u16::MAX));
            shown += d;
            d as u16
        })
        .collect()
}

/// A looping GIF of cloud frames being written frame by frame into an atomically replaced file.
/// Grey frames are indexed into one global palette: the background-to-foreground ramp that the
/// frames' levels already index, so no quantizer runs (exact, fast, deterministic). Colour
/// frames get a palette of their own from [`super::quantise`], optionally dithered.
pub struct GifSequence {
    writer: FrameWriter<std::io::BufWriter<std::fs::File>>,
    file: nimbus_base::files::AtomicFile,
    palette: Vec<Rgb>,
    dither: bool,
}

impl std::fmt::Debug for GifSequence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifSequence")
            .field("path", &self.file.path())
            .field("frames", &self.writer.count)
            .finish()
    }
}

impl GifSequence {
    /// Starts a looping GIF of `width` x `height` frames with the given palette.
    ///
    /// # Errors
    /// [`Error::Encode`] for sizes GIF cannot hold; the errors of [`nimbus_base::files::AtomicFile::create`].
    pub fn create(path: &Path, width: u32, height: u32, palette: &[Rgb]) -> Result<GifSequence> {
        let mut file = nimbus_base::files::AtomicFile::create(path)?;
        let handle = file.file().try_clone().map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
            user_fixable: false,
        })?;
        let colours: Vec<[u8; 3]> = palette.iter().map(|c| c.0).collect();
        let spec = GifSpec {
            width,
            height,
            palette: Some(&colours),
            rgb_speed: 10,
        };
        let writer = FrameWriter::new(
            std::io::BufWriter::with_capacity(1 << 16, handle),
            path,
            &spec,
        )?;
        Ok(GifSequence {
            writer,
            file,
            palette: palette.to_vec(),
            dither: false,
        })
    }

    /// Dithers colour frames (Floyd-Steinberg) when `dither` is true.
    pub fn with_dither(mut self, dither: bool) -> GifSequence {
        self.dither = dither;
        self
    }

    /// Appends an image shown for `delay` hundredths of a second: indexed into the global
    /// palette when it has the animation's ramp, with its own ramp as a local palette when it
    /// has another, quantised when it has none (colour frames).
    ///
    /// # Errors
    /// [`Error::Encode`] when its size differs or the write fails.
    pub fn add(&mut self, image: &Image, delay: u16) -> Result<()> {
        if (image.width(), image.height())
            != (u32::from(self.writer.width), u32::from(self.writer.height))
        {
            return Err(self.writer.fail(format!(
                "frame is {}x{}, the animation {}x{}",
                image.width(),
                image.height(),
                self.writer.width,
                self.writer.height
            )));
        }
        let pixels = match image.indexed() {
            Some(ix) if ix.palette() == self.palette => GifPixels::Indexed(ix.levels().to_vec()),
            Some(ix) => GifPixels::Local {
                indices: ix.levels().to_vec(),
                palette: ix.palette().iter().map(|c| c.0).collect(),
            },
            None => {
                let rgb: Vec<u8> = match image.channels() {
                    1 => image.data().iter().flat_map(|&v| [v; 3]).collect(),
                    _ => image.data().to_vec(),
                };
                let width = image.width() as usize;
                let q = super::quantise::quantise(&rgb, width, DEFAULT_SPEED, self.dither);
                GifPixels::Local {
                    indices: q.indices,
                    palette: q.palette,
                }
            }
        };
        self.writer.push(&GifFrame { pixels, delay })
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.writer.count
    }

    /// Writes the trailer and renames the file into place.
    ///
    /// # Errors
    /// When there is no frame, or flushing or renaming fails.
    pub fn finish(self) -> Result<()> {
        let path = self.file.path().to_path_buf();
        let buffered = self.writer.finish()?;
        buffered.into_inner().map_err(|e| Error::Encode {
            path,
            message: e.error().to_string(),
        })?;
        self.file.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_base::pixmap::ramp;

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

    #[test]
    fn colour_frames_get_their_own_palettes_beside_grey_ones() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.gif");
        let pal = ramp(Rgb::BLACK, Rgb::WHITE);
        let mut g = GifSequence::create(&path, 4, 2, &pal)
            .unwrap()
            .with_dither(true);
        g.add(&Image::from_levels(vec![200; 8], 4, 2, pal.clone()), 4)
            .unwrap();
        let colours = [[250, 20, 10], [10, 30, 240], [20, 200, 40], [250, 250, 250]];
        let rgb: Vec<u8> = (0..8).flat_map(|i| colours[i % 4]).collect();
        g.add(&Image::rgb(4, 2, rgb), 4).unwrap();
        g.finish().unwrap();
        let frames = decode(&std::fs::read(&path).unwrap());
        assert_eq!(frames.len(), 2);
        assert_eq!(&frames[0].0[..4], &[200, 200, 200, 255]);
        for (i, px) in frames[1].0.chunks_exact(4).enumerate() {
            let want = colours[i % 4];
            let err: i32 = (0..3)
                .map(|c| (i32::from(px[c]) - i32::from(want[c])).abs())
                .sum();
            assert!(err < 24, "pixel {i}: {px:?} for {want:?}");
        }
    }

    #[test]
    fn delays_carry_rounding_and_never_drop_below_two() {
        assert_eq!(gif_delays(30.0, 6), vec![3, 3, 4, 3, 3, 4]);
        assert_eq!(
            gif_delays(30.0, 30)
                .iter()
                .map(|&d| u32::from(d))
                .sum::<u32>(),
            100
        );
        assert_eq!(
            gif_delays(24.0, 24)
                .iter()
                .map(|&d| u32::from(d))
                .sum::<u32>(),
            100
        );
        assert!(gif_delays(100.0, 10).iter().all(|&d| d == 2));
        assert_eq!(gif_delays(10.0, 3), vec![10, 10, 10]);
    }

    #[test]
    fn gif_round_trips_frames_and_delays() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.gif");
        let pal = ramp(Rgb::BLACK, Rgb::WHITE);
        let mut g = GifSequence::create(&path, 4, 2, &pal).unwrap();
        for (i, d) in [3u16, 4].iter().enumerate() {
            let img = Image::from_levels(vec![i as u8 * 100; 8], 4, 2, pal.clone());
            g.add(&img, *d).unwrap();
        }
        // Nothing at the destination until the GIF is finished.
        assert!(!path.exists());
        g.finish().unwrap();
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::Indexed);
        let mut dec = opts.read_info(std::fs::File::open(&path).unwrap()).unwrap();
        let mut delays = Vec::new();
        let mut first = Vec::new();
        while let Some(f) = dec.read_next_frame().unwrap() {
            delays.push(f.delay);
            first.push(f.buffer[0]);
        }
        assert_eq!(delays, vec![3, 4]);
        assert_eq!(first, vec![0, 100]);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

//! Animated GIFs of cloud frames, streamed frame by frame into an atomically written file.
//!
//! Frames are written with a global 256-colour palette: the ramp from background to foreground
//! that the frames' levels already index, so no quantizer runs (exact, fast, deterministic).

use std::io::BufWriter;
use std::path::Path;

use super::AtomicFile;
use crate::render::{Image, Rgb};
use crate::{Error, Result};

/// The GIF delays of `frames` frames at `fps`, in hundredths of a second.
///
/// GIF delays are whole centiseconds, so the rounding error is carried from frame to frame
/// (30 fps gives 3, 3, 4, 3, 3, 4, ...: the animation keeps the right length), and no delay is
/// below 2 because browsers play 0 and 1 as 10. At more than 50 fps the animation therefore
/// plays slower than real time.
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

/// A looping GIF being written.
pub struct GifSequence {
    encoder: gif::Encoder<BufWriter<std::fs::File>>,
    file: Option<AtomicFile>,
    width: u32,
    height: u32,
    palette: Vec<Rgb>,
    frames: usize,
}

impl std::fmt::Debug for GifSequence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GifSequence")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("frames", &self.frames)
            .finish()
    }
}

fn encode_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Encode {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl GifSequence {
    /// Starts a looping GIF of `width` x `height` frames with the given 256-colour palette.
    ///
    /// # Errors
    /// [`Error::Usage`] for sizes over 65535, the errors of [`AtomicFile::create`].
    pub fn create(path: &Path, width: u32, height: u32, palette: &[Rgb]) -> Result<GifSequence> {
        let (w, h) = match (u16::try_from(width), u16::try_from(height)) {
            (Ok(w), Ok(h)) => (w, h),
            _ => {
                return Err(Error::Usage(format!(
                    "a GIF is at most 65535 pixels a side, not {width}x{height}"
                )));
            }
        };
        let mut file = AtomicFile::create(path)?;
        let handle = file.file().try_clone().map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
            user_fixable: false,
        })?;
        let flat: Vec<u8> = palette.iter().flat_map(|c| c.0).collect();
        let mut encoder = gif::Encoder::new(BufWriter::with_capacity(1 << 16, handle), w, h, &flat)
            .map_err(|e| encode_err(path, e))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| encode_err(path, e))?;
        Ok(GifSequence {
            encoder,
            file: Some(file),
            width,
            height,
            palette: palette.to_vec(),
            frames: 0,
        })
    }

    /// Appends a frame shown for `delay` hundredths of a second.
    ///
    /// # Errors
    /// [`Error::Usage`] when the frame's size or palette differs from the GIF's.
    pub fn add(&mut self, image: &Image, delay: u16) -> Result<()> {
        let path = self
            .file
            .as_ref()
            .map(|f| f.path().to_path_buf())
            .unwrap_or_default();
        let indexed = image
            .indexed
            .as_ref()
            .filter(|ix| ix.palette == self.palette)
            .ok_or_else(|| Error::Usage("GIF frames must share the animation's palette".into()))?;
        if (image.width, image.height) != (self.width, self.height) {
            return Err(Error::Usage(format!(
                "GIF frame is {}x{}, the animation {}x{}",
                image.width, image.height, self.width, self.height
            )));
        }
        let mut frame = gif::Frame::from_indexed_pixels(
            self.width as u16,
            self.height as u16,
            indexed.levels.clone(),
            None,
        );
        frame.delay = delay;
        self.encoder
            .write_frame(&frame)
            .map_err(|e| encode_err(&path, e))?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Writes the trailer and renames the file into place.
    ///
    /// # Errors
    /// When flushing or renaming fails.
    pub fn finish(mut self) -> Result<()> {
        let file = self.file.take().expect("finish is called once");
        let path = file.path().to_path_buf();
        let writer = self
            .encoder
            .into_inner()
            .map_err(|e| encode_err(&path, e))?;
        writer
            .into_inner()
            .map_err(|e| encode_err(&path, e.error()))?;
        file.commit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::ramp;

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

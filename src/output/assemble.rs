//! `nimbus assemble`: a GIF from the `<scene-stem>_NNNNN.png` frames in a directory, for
//! renders split across machines with `--shard`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::gif::{GifFrame, GifPixels, GifSpec, gif_delays, write_gif};
use crate::{Error, Result, Setting};

/// Frame files found in a directory: stem -> (index -> path).
fn frame_files(dir: &Path) -> Result<BTreeMap<String, BTreeMap<usize, PathBuf>>> {
    let read = std::fs::read_dir(dir).map_err(|source| Error::Read {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut found: BTreeMap<String, BTreeMap<usize, PathBuf>> = BTreeMap::new();
    for entry in read.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(base) = name.strip_suffix(".png") else {
            continue;
        };
        let Some((stem, digits)) = base.rsplit_once('_') else {
            continue;
        };
        if digits.len() != 5 || !digits.bytes().all(|b| b.is_ascii_digit()) || stem.is_empty() {
            continue;
        }
        if let Ok(i) = digits.parse::<usize>() {
            found
                .entry(stem.to_string())
                .or_default()
                .insert(i, entry.path());
        }
    }
    Ok(found)
}

/// Builds a looping GIF at `fps` (by default the rate the frames' manifest records) from the frames of `stem` (or of the only stem present) in
/// `dir`, in index order; anything else in the directory (a watch preview, a manifest) is
/// skipped. Frames must be contiguous and share one size. Grey frames are written exactly with
/// a grey palette; colour frames with the palette of their colours when there are at most 256
/// of them, and quantized otherwise. Returns the number of frames.
///
/// # Errors
/// [`Error::Usage`] when there are no frames, several stems and none chosen, a gap in the
/// indices, frames of different sizes, or no frame rate given or recorded; [`Error::Read`]
/// for unreadable files. Returns the frame count and the frame rate used.
pub fn assemble_gif(
    dir: &Path,
    out: &Path,
    fps: Option<f64>,
    stem: Option<&str>,
) -> Result<(usize, f64)> {
    if let Some(fps) = fps
        && !(fps.is_finite() && fps > 0.0)
    {
        return Err(Error::Option {
            option: Setting::Fps,
            message: format!("must be positive, got {fps}"),
        });
    }
    let mut found = frame_files(dir)?;
    let (stem, frames) = match stem {
        Some(s) => (s.to_string(), found.remove(s).unwrap_or_default()),
        None if found.len() == 1 => found.pop_first().unwrap_or_default(),
        None if found.is_empty() => (String::new(), BTreeMap::new()),
        None => {
            let stems: Vec<&str> = found.keys().map(String::as_str).collect();
            return Err(Error::Option {
                option: Setting::Stem,
                message: format!(
                    "is needed: {} holds frames of several scenes ({})",
                    dir.display(),
                    stems.join(", ")
                ),
            });
        }
    };
    if frames.is_empty() {
        return Err(Error::Usage(format!(
            "no <stem>_NNNNN.png frames in {}",
            dir.display()
        )));
    }
    let fps = fps
        .or_else(|| super::manifest::Manifest::recorded_fps(dir, &stem))
        .ok_or_else(|| {
            Error::Usage(format!(
                "no manifest in {} records the frame rate of {stem}; give it with --fps",
                dir.display()
            ))
        })?;
    let first = *frames.keys().next().unwrap_or(&0);
    for (k, &i) in frames.keys().enumerate() {
        if i != first + k {
            return Err(Error::Usage(format!(
                "frame {stem}_{:05}.png is missing (frames run from {first} to {}); a shard may not have finished",
                first + k,
                frames.keys().last().unwrap_or(&0)
            )));
        }
    }
    let probe = decode(frames.values().next().expect("non-empty"))?;
    let (w, h) = (probe.width(), probe.height());
    let grey = probe.color().channel_count() < 3;
    let colours = shared_palette(&frames, grey)?;
    let index: std::collections::HashMap<[u8; 3], u8> = colours
        .iter()
        .enumerate()
        .map(|(i, c)| (*c, i as u8))
        .collect();
    let delays = gif_delays(fps, frames.len());
    let pixels = frames.values().zip(delays).map(|(p, delay)| {
        let img = decode(p)?;
        if (img.width(), img.height()) != (w, h) {
            return Err(Error::Usage(format!(
                "{} is {}x{}, the first frame {w}x{h}",
                p.display(),
                img.width(),
                img.height()
            )));
        }
        let pixels = if grey {
            GifPixels::Indexed(img.into_luma8().into_raw())
        } else if !colours.is_empty() {
            GifPixels::Indexed(
                img.into_rgb8()
                    .pixels()
                    .map(|px| index.get(&px.0).copied().unwrap_or(0))
                    .collect(),
            )
        } else {
            GifPixels::Rgb(img.into_rgb8().into_raw())
        };
        Ok(GifFrame { pixels, delay })
    });
    let spec = GifSpec {
        width: w,
        height: h,
        palette: (!colours.is_empty()).then_some(colours.as_slice()),
        rgb_speed: 10,
    };
    write_gif(out, &spec, pixels).map(|n| (n, fps))
}

/// An image file, decoded.
fn decode(p: &Path) -> Result<image::DynamicImage> {
    image::open(p).map_err(|e| Error::Read {
        path: p.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// One palette for every frame when the colours allow it: the 256 greys for grey frames, the
/// colours of all frames when there are at most 256; empty otherwise (each frame quantized).
fn shared_palette(frames: &BTreeMap<usize, PathBuf>, grey: bool) -> Result<Vec<[u8; 3]>> {
    if grey {
        return Ok((0..=255u8).map(|v| [v, v, v]).collect());
    }
    let mut seen = std::collections::BTreeSet::new();
    for p in frames.values() {
        for px in decode(p)?.into_rgb8().pixels() {
            seen.insert(px.0);
            if seen.len() > 256 {
                return Ok(Vec::new());
            }
        }
    }
    Ok(seen.into_iter().collect())
}

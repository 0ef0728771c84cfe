//! `nimbus assemble`: a GIF from the `<scene-stem>_NNNNN.png` frames in a directory, for
//! renders split across machines with `--shard`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::gif::{GifFrame, GifPixels, GifSpec, gif_delays, write_gif};
use nimbus_base::{Error, Result, Setting};

/// Frame files found in a directory: stem -> (index -> path).
fn frame_files(dir: &Path) -> Result<BTreeMap<String, BTreeMap<usize, PathBuf>>> {
    let read = std::fs::read_dir(dir).map_err(|source| Error::Read {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut found: BTreeMap<String, BTreeMap<usize, PathBuf>> = BTreeMap::new();
    for entry in read.flatten() {
        nimbus_base::interrupt::check()?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(base) = name.strip_suffix(".png") else {
            continue;
        };
        let Some((stem, digits)) = base.rsplit_once('_') else {
            continue;
        };
        // Five digits at least: frames past 99999 have more.
        if digits.len() < 5 || !digits.bytes().all(|b| b.is_ascii_digit()) || stem.is_empty() {
            continue;
        }
        // Only regular files (after symlinks): a FIFO would block the decoder.
        if !std::fs::metadata(entry.path()).is_ok_and(|m| m.is_file()) {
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
    // A rate given for the GIF must be one it can play; a recorded one plays as near as it can.
    if let Some(problem) = fps.and_then(super::gif::gif_fps_problem) {
        return Err(Error::Option {
            option: Setting::Fps,
            message: format!(
                "{fps} is not a GIF frame rate ({problem}); give {:.5}..=50",
                super::gif::GIF_MIN_FPS,
                fps = fps.unwrap_or_default()
            ),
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
    check_complete(dir, &stem, &frames)?;
    refuse_own_input(dir, out, &frames)?;
    let fps = fps
        .or_else(|| super::manifest::Manifest::recorded_fps(dir, &stem))
        .ok_or_else(|| {
            Error::Usage(format!(
                "no manifest in {} records the frame rate of {stem}; give it with --fps",
                dir.display()
            ))
        })?;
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
        nimbus_base::interrupt::check()?;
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

/// Checks that `frames` is the whole animation: the range the render manifests of `stem` record
/// (the selection before any shard split, so a shard that never ran shows up as missing frames
/// at either end), or else a gap-free run.
fn check_complete(dir: &Path, stem: &str, frames: &BTreeMap<usize, PathBuf>) -> Result<()> {
    let found_first = *frames.keys().next().unwrap_or(&0);
    let found_last = *frames.keys().last().unwrap_or(&0);
    let recorded = super::manifest::Manifest::selections(dir, stem);
    let (start, end, source) = match recorded.first() {
        Some((name, (start, end))) => {
            if let Some((other, _)) = recorded.iter().find(|(_, s)| *s != (*start, *end)) {
                return Err(Error::Usage(format!(
                    "the manifests {name} and {other} in {} record different frame ranges: \
                     they come from different renders",
                    dir.display()
                )));
            }
            (
                *start,
                *end,
                format!(
                    "the manifest {name} records frames {start} to {}",
                    end.saturating_sub(1)
                ),
            )
        }
        None => (
            found_first,
            found_last + 1,
            format!("frames run from {found_first} to {found_last}"),
        ),
    };
    if let Some(missing) = (start..end).find(|i| !frames.contains_key(i)) {
        return Err(Error::Usage(format!(
            "frame {} is missing ({source}); a shard may not have finished",
            super::frame_file_name(stem, missing)
        )));
    }
    if let Some(extra) = frames.keys().find(|i| !(start..end).contains(*i)) {
        return Err(Error::Usage(format!(
            "frame {} lies outside the render ({source}): it comes from another render",
            super::frame_file_name(stem, *extra)
        )));
    }
    Ok(())
}

/// Refuses an output that would overwrite one of the frames, or any other file nimbus wrote in
/// the frames' directory (everything but a GIF there is a frame, a manifest or a preview).
fn refuse_own_input(dir: &Path, out: &Path, frames: &BTreeMap<usize, PathBuf>) -> Result<()> {
    let canonical = |p: &Path| std::fs::canonicalize(p).ok();
    let out_dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let out_name = out.file_name().map(|n| n.to_string_lossy().into_owned());
    let out_canon = canonical(out_dir)
        .zip(out.file_name())
        .map(|(d, n)| d.join(n));
    let is_input = frames
        .values()
        .any(|f| canonical(f).is_some_and(|f| Some(&f) == out_canon.as_ref()));
    let same_dir = canonical(out_dir).is_some_and(|d| Some(d) == canonical(dir));
    let is_gif = out_name
        .as_deref()
        .is_some_and(|n| n.to_ascii_lowercase().ends_with(".gif"));
    if is_input || (same_dir && !is_gif) {
        return Err(Error::Usage(format!(
            "-o {} would overwrite {} in {}: write the GIF to a .gif file",
            out.display(),
            if is_input {
                "one of the input frames"
            } else {
                "a file nimbus wrote"
            },
            dir.display()
        )));
    }
    Ok(())
}

/// A picture's 8-bit pixels: width, height, channels (1 grey, 2 grey-alpha, 3 RGB, 4 RGBA, as
/// the file has them) and the interleaved samples (16-bit files are read at 8 bits).
///
/// # Errors
/// [`Error::Read`] naming the file when it cannot be read or decoded.
pub fn read_picture(p: &Path) -> Result<(u32, u32, usize, Vec<u8>)> {
    let img = decode(p)?;
    let (w, h) = (img.width(), img.height());
    let colour = img.color();
    Ok(match (colour.has_color(), colour.has_alpha()) {
        (false, false) => (w, h, 1, img.into_luma8().into_raw()),
        (false, true) => (w, h, 2, img.into_luma_alpha8().into_raw()),
        (true, false) => (w, h, 3, img.into_rgb8().into_raw()),
        (true, true) => (w, h, 4, img.into_rgba8().into_raw()),
    })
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
        nimbus_base::interrupt::check()?;
        for px in decode(p)?.into_rgb8().pixels() {
            seen.insert(px.0);
            if seen.len() > 256 {
                return Ok(Vec::new());
            }
        }
    }
    Ok(seen.into_iter().collect())
}

//! What render farms and resumed renders need: shards of the frame range, the resume key of a
//! frame, and the disk budget.

use std::path::PathBuf;

use super::OutputOptions;
use crate::output::PngCompression;
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::{Error, Result};

/// The default disk budget for a render's outputs: 64 GiB.
pub const DEFAULT_MAX_DISK: u64 = 64 << 30;

/// Parses `I/N` with 1 <= I <= N.
///
/// # Errors
/// [`Error::Usage`] for anything else.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::Usage(format!("--shard expects I/N with 1 <= I <= N, got `{s}`"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Block `i` of `n` (1-based, contiguous, sizes differing by at most one) of `range`.
pub fn shard_range(
    range: std::ops::Range<usize>,
    (i, n): (usize, usize),
) -> std::ops::Range<usize> {
    let len = range.len();
    range.start + len * (i - 1) / n..range.start + len * i / n
}

/// The resume key of frame `i`: what its pixels depend on (the scene's content, wherever the
/// file lives, the settings but not the thread count, the frame index, the compression and the
/// nimbus version).
pub fn frame_key(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    compression: PngCompression,
) -> String {
    let mut scene = scene.clone();
    scene.path = PathBuf::new();
    let settings = FrameSettings {
        threads: 1,
        ..settings.clone()
    };
    let text = format!(
        "{scene:?}|{settings:?}|{i}|{compression:?}|{}",
        env!("CARGO_PKG_VERSION")
    );
    crate::output::manifest::sha256_hex(text.as_bytes())
}

/// Refuses outputs that would exceed the disk budget (uncompressed size as the upper bound).
///
/// # Errors
/// [`Error::Budget`] with the estimate and the flag that raises the limit.
pub fn check_disk(settings: &FrameSettings, frames: usize, out: &OutputOptions) -> Result<()> {
    let frame_bytes = u64::from(settings.width) * u64::from(settings.height) * 3;
    let per_frame = frame_bytes * (u64::from(out.png) + u64::from(out.gif));
    let total = per_frame.saturating_mul(frames as u64);
    if total > out.max_disk {
        return Err(Error::Budget {
            what: format!(
                "{frames} frames of {}x{} pixels",
                settings.width, settings.height
            ),
            estimate: crate::render::human_bytes(total),
            limit: crate::render::human_bytes(out.max_disk),
            flag: "--max-disk".into(),
        });
    }
    Ok(())
}

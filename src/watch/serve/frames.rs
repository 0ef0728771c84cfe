//! `/frame.png`: any frame of the newest good scene, rendered on demand at preview quality for
//! the page's time slider, cached per version. A newer save cancels a render in progress (its
//! requester gets 409 and asks again), and renders run one at a time so a fast scrub cannot
//! queue up work for both cores.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::live::{Live, SceneVersion};
use crate::output::{PngCompression, encode_png};
use crate::pipeline::{Reporter, render_scene_frame};
use crate::render::Progress;
use crate::{Error, Result};

/// Frames kept per version (a few tens of MB at 512x512), so a long animation cannot fill memory.
const MAX_CACHED: usize = 256;

/// Rendered frames of one version.
#[derive(Default)]
pub(super) struct FrameCache {
    version: u64,
    pngs: HashMap<usize, Arc<Vec<u8>>>,
}

/// A render that stops once a newer scene arrives or the server stops.
struct Stale<'a> {
    live: &'a Live,
    version: u64,
}

impl Progress for Stale<'_> {
    fn cancelled(&self) -> bool {
        self.live.version() != self.version || self.live.is_shut_down()
    }
}

impl Reporter for Stale<'_> {}

/// Which frame a query asks for: `t=SECONDS` (nearest frame) or `frame=N`.
///
/// # Errors
/// A message for a 400 response.
pub(super) fn frame_index(
    scene: &crate::scene::Scene,
    t: Option<&str>,
    frame: Option<&str>,
) -> Result<usize, String> {
    match (t, frame) {
        (Some(t), None) => match t.parse::<f64>() {
            Ok(t) if t.is_finite() && t >= 0.0 => Ok(scene.nearest_frame(t)),
            _ => Err(format!("t must be a time in seconds >= 0, got `{t}`")),
        },
        (None, Some(f)) => match f.parse::<usize>() {
            Ok(i) if i < scene.frame_count() => Ok(i),
            _ => Err(format!(
                "frame must be a frame number from 0 to {}, got `{f}`",
                scene.frame_count() - 1
            )),
        },
        (Some(_), Some(_)) => Err("give t or frame, not both".into()),
        (None, None) => Err("give t=SECONDS or frame=N".into()),
    }
}

/// The PNG of frame `index` of `current`, from the cache or rendered now.
///
/// # Errors
/// [`Error::Interrupted`] when a newer scene arrived meanwhile; a render or encode error.
pub(super) fn frame_png(
    live: &Live,
    cache: &Mutex<FrameCache>,
    current: &SceneVersion,
    index: usize,
) -> Result<Arc<Vec<u8>>> {
    // Holding the lock while rendering is the point: one render at a time.
    let mut cache = cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if cache.version != current.version {
        cache.version = current.version;
        cache.pngs.clear();
    }
    if let Some(png) = cache.pngs.get(&index) {
        return Ok(png.clone());
    }
    let stale = Stale {
        live,
        version: current.version,
    };
    if stale.cancelled() {
        return Err(Error::Interrupted);
    }
    let (image, _) = render_scene_frame(&current.scene, &current.settings, index, &stale)?;
    let mut png = Vec::new();
    encode_png(
        &mut png,
        std::path::Path::new("frame.png"),
        &image.data,
        image.width,
        image.height,
        image.channels,
        PngCompression::Fast,
    )?;
    let png = Arc::new(png);
    if cache.pngs.len() >= MAX_CACHED {
        cache.pngs.clear();
    }
    cache.pngs.insert(index, png.clone());
    Ok(png)
}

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
            // Past the end is out of range, as for `render --time` (half a frame of slack,
            // where the nearest frame is the last).
            Ok(s) if s.is_finite() && s > scene.duration() + 0.5 / scene.fps() => Err(format!(
                "t = {t} is past the end of the animation: it lasts {} s",
                scene.duration()
            )),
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
/// [`crate::Failure::Interrupted`] when a newer scene arrived meanwhile; a render or encode error.
pub(super) fn frame_png(
    live: &Live,
    cache: &Mutex<FrameCache>,
    current: &SceneVersion,
    index: usize,
) -> Result<Arc<Vec<u8>>> {
    let stale = Stale {
        live,
        version: current.version,
    };
    // Checked first, so a late request for an old version cannot empty the newer cache.
    if stale.cancelled() {
        return Err(Error::Base(crate::Failure::Interrupted));
    }
    // Holding the lock while rendering is the point: one render at a time.
    let mut cache = cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if stale.cancelled() {
        return Err(Error::Base(crate::Failure::Interrupted)); // a save came while this request waited its turn
    }
    if cache.version != current.version {
        cache.version = current.version;
        cache.pngs.clear();
    }
    if let Some(png) = cache.pngs.get(&index) {
        return Ok(png.clone());
    }
    // A render that panics answers this request with its error; the server and the cache live on.
    let rendered = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        render_scene_frame(&current.scene, &current.settings, index, &stale)
    }));
    let (image, _) = rendered.map_err(|p| crate::watch::panicked(p.as_ref()))??;
    let mut png = Vec::new();
    encode_png(
        &mut png,
        std::path::Path::new("frame.png"),
        image.data(),
        image.width(),
        image.height(),
        image.channels(),
        PngCompression::Fast,
    )?;
    let png = Arc::new(png);
    if cache.pngs.len() >= MAX_CACHED {
        cache.pngs.clear();
    }
    cache.pngs.insert(index, png.clone());
    Ok(png)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::pipeline::{Overrides, frame_settings};

    fn scene_version(live: &Live, version: u64, seed: u32) -> SceneVersion {
        let text = format!(
            "Scene(canvas: (size: (32, 16), supersample: 1), render: (points: 5000, seed: {seed}),
             timeline: (fps: 2, duration: 1.0),
             curves: [(name: \"a\", keyframes: [(time: 0, p0: (0, 0), p1: (1, 2), p2: (2, 0))]),
                      (name: \"b\", keyframes: [(time: 0, p0: (0, 0), p1: (1, -1), p2: (2, 0.5))])])"
        );
        let scene = crate::scene::parse_scene(&text, Path::new("t.ron")).unwrap();
        let settings = frame_settings(&scene, &Overrides::default()).unwrap();
        live.scene(version, Arc::new(scene), settings);
        live.current_scene().unwrap()
    }

    #[test]
    fn frames_are_cached_per_version_and_a_newer_scene_cancels_older_work() {
        let live = Live::default();
        let cache = Mutex::new(FrameCache::default());
        let v1 = scene_version(&live, 1, 1);
        let first = frame_png(&live, &cache, &v1, 1).unwrap();
        assert!(first.starts_with(b"\x89PNG"));
        // The second request is the cached bytes, not a second render.
        assert!(Arc::ptr_eq(
            &first,
            &frame_png(&live, &cache, &v1, 1).unwrap()
        ));
        // A newer save: work for the old version is refused, the new one renders afresh.
        let v2 = scene_version(&live, 2, 2);
        assert!(matches!(
            frame_png(&live, &cache, &v1, 0),
            Err(Error::Base(crate::Failure::Interrupted))
        ));
        let second = frame_png(&live, &cache, &v2, 1).unwrap();
        assert!(!Arc::ptr_eq(&first, &second));
        assert!(matches!(
            frame_png(&live, &cache, &v1, 1),
            Err(Error::Base(crate::Failure::Interrupted))
        ));
        assert!(Arc::ptr_eq(
            &second,
            &frame_png(&live, &cache, &v2, 1).unwrap()
        ));
        assert_ne!(*first, *second, "another seed, other pixels");
        // A stop cancels too.
        live.shut_down();
        assert!(matches!(
            frame_png(&live, &cache, &v2, 0),
            Err(Error::Base(crate::Failure::Interrupted))
        ));
    }

    #[test]
    fn a_query_names_a_time_or_a_frame() {
        let live = Live::default();
        let scene = scene_version(&live, 1, 1).scene;
        assert_eq!(frame_index(&scene, Some("0.4"), None), Ok(1));
        // 1 s at 2 fps: a quarter of a second of slack past the end.
        assert_eq!(frame_index(&scene, Some("1.25"), None), Ok(2));
        assert!(frame_index(&scene, Some("1.26"), None).is_err());
        assert!(frame_index(&scene, Some("9"), None).is_err());
        assert_eq!(frame_index(&scene, None, Some("2")), Ok(2));
        for (t, f) in [
            (Some("-1"), None),
            (Some("inf"), None),
            (None, Some("3")),
            (None, None),
        ] {
            assert!(frame_index(&scene, t, f).is_err(), "{t:?} {f:?}");
        }
        assert!(frame_index(&scene, Some("0"), Some("0")).is_err());
    }
}

//! What render farms and resumed renders need: shards of the frame range, the resume key of a
//! frame, and the disk budget.

use super::OutputOptions;
use crate::output::PngCompression;
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::style::{Layout, ToneMap};
use crate::{Budget, Error, Result, Setting};

/// The default disk budget for a render's outputs: 64 GiB.
pub const DEFAULT_MAX_DISK: u64 = 64 << 30;

/// Parses `I/N` with 1 <= I <= N.
///
/// # Errors
/// [`crate::Failure::Usage`] for anything else.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    parse_share(s, Setting::Shard)
}

/// Parses `I/N` with 1 <= I <= N for the setting `option`.
///
/// # Errors
/// [`crate::Failure::Option`] naming `option` for anything else.
pub fn parse_share(s: &str, option: Setting) -> Result<(usize, usize)> {
    let bad = || {
        Error::Base(crate::Failure::Option {
            option,
            message: format!("expects I/N with 1 <= I <= N (or auto), got `{s}`"),
        })
    };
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

/// The resume key of frame `i`: a hash of an explicit serialisation of what its pixels depend
/// on, and nothing else: the frame's curves in pool order (control points, u, weight; not
/// their names), the frame index (it picks the random streams), the settings that shape the
/// image (not the thread count or the memory budget), the PNG compression and the nimbus
/// version. Editing a keyframe invalidates only the frames whose curves it changes; editing a
/// segmentation job, a curve's name or where the scene file lives invalidates none.
pub fn frame_key(
    scene: &Scene,
    settings: &FrameSettings,
    i: usize,
    compression: PngCompression,
) -> String {
    let mut key = KeyBytes::default();
    key.text(env!("CARGO_PKG_VERSION"));
    key.u64(i as u64);
    let (curves, _) = super::curves_at::<crate::geom::QuadBezier>(scene, scene.frame_time(i));
    key.u64(curves.len() as u64);
    for c in &curves {
        for p in c.curve.points() {
            key.f64(p.x);
            key.f64(p.y);
        }
        key.f64(c.u);
        key.f64(c.weight);
    }
    let s = settings;
    for v in [s.width, s.height, s.supersample] {
        key.u64(u64::from(v));
    }
    key.u64(s.points);
    key.u64(s.seed);
    key.u64(s.warmup.map_or(u64::MAX, u64::from));
    match s.tone {
        ToneMap::Points => key.u64(0),
        ToneMap::Density { floor, saturation } => {
            key.u64(1);
            key.f64(floor);
            key.u64(saturation.map_or(u64::MAX, u64::from));
        }
        ToneMap::Log { exposure, gamma } => {
            key.u64(2);
            key.f64(exposure);
            key.f64(gamma);
        }
    }
    key.u64(match s.layout {
        Layout::Cloud => 0,
        Layout::SideBySide => 1,
    });
    for v in [s.view.min.x, s.view.min.y, s.view.max.x, s.view.max.y] {
        key.f64(v);
    }
    key.bytes(&s.background.0);
    key.bytes(&s.foreground.0);
    key.u64(match compression {
        PngCompression::Fast => 0,
        PngCompression::Small => 1,
    });
    // A wind's shear (a calm frame's key is as it always was).
    let shear = scene.shear_at(scene.frame_time(i));
    if shear != 0.0 {
        key.text("wind");
        key.f64(shear);
    }
    // A lit frame's light (an unlit frame's key is as it always was).
    if let Some(l) = &s.light {
        let at = l.at(scene.frame_time(i));
        key.text(&format!(
            "light {at:?} {} {} {:?} {:?}",
            l.volume, l.octaves, l.bounds, l.turbulence_seed
        ));
        key.u64(u64::from(s.transparent));
        key.u64(u64::from(s.depth));
    }
    crate::output::sha256_hex(&key.0)
}

/// The bytes a resume key hashes: fixed-width little-endian numbers, length-prefixed text.
#[derive(Default)]
struct KeyBytes(Vec<u8>);

impl KeyBytes {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// The exact bits: a key must change with any change of the value.
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn bytes(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.0.extend_from_slice(b);
    }
    fn text(&mut self, t: &str) {
        self.bytes(t.as_bytes());
    }
}

/// Refuses outputs that would exceed the disk budget (uncompressed size as the upper bound).
///
/// # Errors
/// [`crate::Failure::Budget`] with the estimate and the budget it exceeds.
pub fn check_disk(settings: &FrameSettings, frames: usize, out: &OutputOptions) -> Result<()> {
    let frame_bytes = u64::from(settings.width) * u64::from(settings.height) * 3;
    let per_frame = frame_bytes * (u64::from(out.png) + u64::from(out.gif));
    let total = per_frame.saturating_mul(frames as u64);
    if total > out.max_disk {
        return Err(Error::Base(crate::Failure::Budget {
            what: format!(
                "{frames} frames of {}x{} pixels",
                settings.width, settings.height
            ),
            estimate: crate::render::human_bytes(total),
            limit: crate::render::human_bytes(out.max_disk),
            budget: Budget::Disk,
        }));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    const SCENE: &str = r#"
[timeline]
fps = 2
duration = 1
[[curves]]
name = "a"
[[curves.keyframes]]
time = 0
control = [[-1, 0], [0, 1], [1, 0]]
[[curves.keyframes]]
time = 1
control = [[-1, 0], [0, 2], [1, 0]]
"#;

    fn keys(text: &str, path: &str) -> Vec<String> {
        let scene = parse_scene(text, std::path::Path::new(path)).unwrap();
        let settings = super::super::frame_settings(&scene, &Default::default()).unwrap();
        (0..scene.frame_count())
            .map(|i| frame_key(&scene, &settings, i, PngCompression::Fast))
            .collect()
    }

    #[test]
    fn keys_follow_the_pixels_not_the_file() {
        let base = keys(SCENE, "a.toml");
        assert_eq!(base.len(), 3);
        assert!(base[0] != base[1] && base[1] != base[2]);
        // Another folder, a renamed curve, a segmentation job: the same pixels, the same keys.
        assert_eq!(keys(SCENE, "/elsewhere/a.toml"), base);
        assert_eq!(keys(&SCENE.replace("\"a\"", "\"b\""), "a.toml"), base);
        let with_job =
            format!("{SCENE}[[jobs]]\nmesh = \"synthetic:molar\"\nmethod = \"bottom-up\"\n");
        assert_eq!(keys(&with_job, "a.toml"), base);
        // Moving the last keyframe changes the last frame (and, through the fitted view, the
        // others), so its key changes.
        let moved = keys(&SCENE.replace("[0, 2]", "[0, 3]"), "a.toml");
        assert_ne!(moved[2], base[2]);
    }
}

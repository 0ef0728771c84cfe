//! `wind`: a shear that leans the cloud, exactly: each frame's pooled IFS is conjugated by
//! (x, h) -> (x + shear · h, h), h the height (y in a 2-D scene, z in a 3-D one), so the
//! attractor is the sheared attractor. One schema serves the wind and its keyframes, as for
//! the light.

use serde::Deserialize;

use super::SceneError;
use super::raw::{NonNegative, Shear};
use super::validate::Ctx;
use nimbus_geom::timeline::{Ease, ValueTrack};

/// `wind: (...)` as written, or one of its keyframes.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWind {
    /// A keyframe's time in seconds.
    time: Option<NonNegative>,
    /// A keyframe's interpolation into it.
    ease: Option<Ease>,
    /// Horizontal lean per unit of height.
    shear: Option<Shear>,
    /// Keyframes (the wind itself only).
    #[serde(default)]
    keyframes: Vec<RawWind>,
}

/// A scene's wind over time.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    shear: ValueTrack,
}

impl Wind {
    /// The shear at time `t` (keyframes interpolate with their eases).
    pub fn shear_at(&self, t: f64) -> f64 {
        self.shear.sample(t)[0]
    }
}

/// The scene's wind, checked: keyframe times increase, `time`/`ease` only in keyframes,
/// `keyframes` only on the wind itself; a keyframe without `shear` holds the one before.
pub(super) fn wind(cx: &Ctx<'_>, raw: Option<&RawWind>) -> Result<Option<Wind>, SceneError> {
    let Some(w) = raw else {
        return Ok(None);
    };
    let at = cx
        .key("wind", 0)
        .map(|r| r.start)
        .or_else(|| cx.table("wind"))
        .unwrap_or(0);
    if w.time.is_some() || w.ease.is_some() {
        let key = if w.time.is_some() { "time" } else { "ease" };
        return Err(cx.err(
            cx.key(key, at),
            format!(
                "`wind.{key}` belongs in a keyframe: write `keyframes: [(time: T, shear: S)]` \
                 inside `wind`"
            ),
        ));
    }
    let mut shear = w.shear.map_or(0.0, |s| s.0);
    let mut keys = Vec::with_capacity(w.keyframes.len() + 1);
    let mut last = f64::NEG_INFINITY;
    for (k, key) in w.keyframes.iter().enumerate() {
        let here = || {
            cx.nth_key("time", at, k)
                .or_else(|| cx.key("keyframes", at))
        };
        let Some(time) = key.time else {
            return Err(cx.err(
                cx.key("keyframes", at),
                format!("wind keyframe {k} has no `time`"),
            ));
        };
        if !key.keyframes.is_empty() {
            return Err(cx.err(
                here(),
                format!("wind keyframe {k}: `keyframes` belong on the wind itself"),
            ));
        }
        if time.0 <= last {
            return Err(cx.err(
                here(),
                format!(
                    "wind keyframe {k} at t = {} s does not come after the previous one at t = \
                     {last} s; keyframe times must increase",
                    time.0
                ),
            ));
        }
        if keys.is_empty() && time.0 > 0.0 {
            keys.push((0.0, vec![shear], Ease::Linear));
        }
        last = time.0;
        shear = key.shear.map_or(shear, |s| s.0);
        keys.push((time.0, vec![shear], key.ease.unwrap_or_default()));
    }
    if keys.is_empty() {
        keys.push((0.0, vec![shear], Ease::Linear));
    }
    Ok(Some(Wind {
        shear: ValueTrack::new(keys),
    }))
}

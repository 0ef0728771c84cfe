//! `wind`: a shear that leans the cloud, exactly: each frame's pooled IFS is conjugated by
//! (x, h) -> (x + shear · h, h), h the height (y in a 2-D scene, z in a 3-D one), so the
//! attractor is the sheared attractor. One schema serves the wind and its keyframes, as for
//! the light.

use serde::Deserialize;

use super::SceneError;
use super::raw::{NonNegative, Shear};
use super::validate::{Ctx, Keyed};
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
    let block = Keyed::new(cx, "wind", w.time.is_some(), w.ease.is_some())?;
    let times = block.times(w.keyframes.iter().map(|k| k.time.map(|t| t.0)))?;
    let shear = w.shear.map_or(0.0, |s| s.0);
    if let Some(k) = w.keyframes.iter().position(|k| !k.keyframes.is_empty()) {
        return Err(block.err_in(
            k,
            format!("wind keyframe {k}: `keyframes` belong on the wind itself"),
        ));
    }
    let keys = w
        .keyframes
        .iter()
        .zip(times)
        .map(|(key, time)| (time, key.shear.map(|s| s.0), key.ease.unwrap_or_default()));
    Ok(Some(Wind {
        shear: ValueTrack::held(shear, keys),
    }))
}

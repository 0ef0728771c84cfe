//! `light`: a cloud lit as a volume (docs/light.md). One schema serves the light itself and
//! its keyframes: a keyframe gives a `time` (and an `ease`) and any of the numbers that move;
//! the light itself gives no time, and only it sets what does not move (`volume`, `octaves`).

use serde::Deserialize;

use super::SceneError;
use super::raw::{
    Amount, Asymmetry, Colour, Elevation, Erosion, Finite, NonNegative, Octaves, Positive,
    Roughness, Smoothing, Unit, VolumeSide,
};
use super::validate::{Ctx, Keyed};
use nimbus_base::style::Rgb;
use nimbus_geom::timeline::Ease;

/// `light: (...)` as written, or one of its keyframes.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLight {
    /// A keyframe's time in seconds.
    time: Option<NonNegative>,
    /// A keyframe's interpolation into it.
    ease: Option<Ease>,
    /// Where the sun stands.
    sun: Option<RawSun>,
    /// The sun's colour.
    #[serde(alias = "sun_color")]
    sun_colour: Option<Colour>,
    /// The sun's irradiance.
    sun_intensity: Option<Amount>,
    /// The sky's gradient.
    sky: Option<RawSky>,
    /// Scale of the skylight.
    ambient: Option<Amount>,
    /// Extinction per world unit at the mean density.
    extinction: Option<Amount>,
    /// Scattering over extinction.
    albedo: Option<Unit>,
    /// The phase function's lobes.
    phase: Option<RawPhase>,
    /// Smoothing of the density, voxels.
    smoothing: Option<Smoothing>,
    /// A 2-D scene's slab thickness.
    thickness: Option<Positive>,
    /// Radiance scale before the tone curve.
    exposure: Option<Positive>,
    /// Fractal noise eroding the density.
    turbulence: Option<RawTurbulence>,
    /// Voxels along the longest side (the light itself only).
    volume: Option<VolumeSide>,
    /// Scattering octaves (the light itself only).
    octaves: Option<Octaves>,
    /// Keyframes (the light itself only).
    #[serde(default)]
    keyframes: Vec<RawLight>,
}

/// `sun: (azimuth: A, elevation: E)`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSun {
    azimuth: Option<Finite>,
    elevation: Option<Elevation>,
}

/// `sky: (zenith: C, horizon: C)`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSky {
    zenith: Option<Colour>,
    horizon: Option<Colour>,
}

/// `turbulence: (amount: A, scale: S, roughness: R, seed: N)`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTurbulence {
    amount: Option<Erosion>,
    scale: Option<Positive>,
    roughness: Option<Roughness>,
    /// The noise's seed (the light itself only).
    seed: Option<u64>,
}

/// `phase: (forward: G, backward: G, mix: M)`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPhase {
    forward: Option<Asymmetry>,
    backward: Option<Asymmetry>,
    mix: Option<Unit>,
}

/// The numbers of a light as a scene writes them, at the light itself or at a keyframe: `None`
/// where not given (the light's defaults, or the keyframe before, hold).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LightFields {
    /// Degrees: the sun's azimuth.
    pub azimuth: Option<f64>,
    /// Degrees: the sun's elevation.
    pub elevation: Option<f64>,
    /// The sun's colour.
    pub sun_colour: Option<Rgb>,
    /// The sun's irradiance.
    pub sun_intensity: Option<f64>,
    /// The sky at the top of the picture.
    pub zenith: Option<Rgb>,
    /// The sky at the bottom.
    pub horizon: Option<Rgb>,
    /// Scale of the skylight.
    pub ambient: Option<f64>,
    /// Extinction per world unit at the mean density of the voxels hit.
    pub extinction: Option<f64>,
    /// Scattering over extinction.
    pub albedo: Option<f64>,
    /// The forward lobe's asymmetry.
    pub forward: Option<f64>,
    /// The backward lobe's asymmetry.
    pub backward: Option<f64>,
    /// The forward lobe's weight.
    pub mix: Option<f64>,
    /// Smoothing of the density, voxels.
    pub smoothing: Option<f64>,
    /// A 2-D scene's slab thickness, world units.
    pub thickness: Option<f64>,
    /// Radiance scale before the tone curve.
    pub exposure: Option<f64>,
    /// How strongly fractal noise erodes the density.
    pub turbulence: Option<f64>,
    /// The noise's largest feature, world units.
    pub turbulence_scale: Option<f64>,
    /// Each octave of the noise's amplitude over the one before: the outline's roughness.
    pub roughness: Option<f64>,
}

/// A light keyframe: the fields it sets from its time on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightKeyframe {
    /// Time in seconds.
    pub time: f64,
    /// The fields it sets.
    pub fields: LightFields,
    /// Interpolation from the previous keyframe into this one.
    pub ease: Ease,
}

/// A scene's light as written; the pipeline fills in the defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct LightSpec {
    /// The light's own fields.
    pub fields: LightFields,
    /// Keyframes, in increasing time.
    pub keyframes: Vec<LightKeyframe>,
    /// Voxels along the volume's longest side.
    pub volume: Option<u32>,
    /// Scattering octaves.
    pub octaves: Option<u32>,
    /// The turbulence's seed.
    pub turbulence_seed: Option<u64>,
}

impl RawLight {
    fn fields(&self) -> LightFields {
        let sun = self.sun.unwrap_or_default();
        let sky = self.sky.unwrap_or_default();
        let phase = self.phase.unwrap_or_default();
        let turbulence = self.turbulence.unwrap_or_default();
        LightFields {
            azimuth: sun.azimuth.map(|v| v.0),
            elevation: sun.elevation.map(|v| v.0),
            sun_colour: self.sun_colour.map(|c| c.0),
            sun_intensity: self.sun_intensity.map(|v| v.0),
            zenith: sky.zenith.map(|c| c.0),
            horizon: sky.horizon.map(|c| c.0),
            ambient: self.ambient.map(|v| v.0),
            extinction: self.extinction.map(|v| v.0),
            albedo: self.albedo.map(|v| v.0),
            forward: phase.forward.map(|v| v.0),
            backward: phase.backward.map(|v| v.0),
            mix: phase.mix.map(|v| v.0),
            smoothing: self.smoothing.map(|v| v.0),
            thickness: self.thickness.map(|v| v.0),
            exposure: self.exposure.map(|v| v.0),
            turbulence: turbulence.amount.map(|v| v.0),
            turbulence_scale: turbulence.scale.map(|v| v.0),
            roughness: turbulence.roughness.map(|v| v.0),
        }
    }
}

/// The scene's light, checked: keyframes in increasing time, `time`/`ease` only in keyframes,
/// `volume`/`octaves`/`keyframes` only on the light itself, `thickness` only in a 2-D scene.
pub(super) fn light(
    cx: &Ctx<'_>,
    raw: Option<&RawLight>,
    space: bool,
) -> Result<Option<LightSpec>, SceneError> {
    let Some(l) = raw else {
        return Ok(None);
    };
    let block = Keyed::new(cx, "light", l.time.is_some(), l.ease.is_some())?;
    let thick = l.thickness.is_some() || l.keyframes.iter().any(|k| k.thickness.is_some());
    if space && thick {
        return Err(block.err_at(
            "thickness",
            "`light.thickness` is the depth of a 2-D scene's slab; a 3-D scene's volume is as \
             deep as its cloud",
        ));
    }
    let times = block.times(l.keyframes.iter().map(|k| k.time.map(|t| t.0)))?;
    let mut keyframes = Vec::with_capacity(l.keyframes.len());
    for (k, (key, time)) in l.keyframes.iter().zip(times).enumerate() {
        let seeded = key.turbulence.is_some_and(|t| t.seed.is_some());
        if key.volume.is_some() || key.octaves.is_some() || seeded || !key.keyframes.is_empty() {
            return Err(block.err_in(
                k,
                format!(
                    "light keyframe {k}: `volume`, `octaves`, `turbulence.seed` and `keyframes` \
                     are set once, on the light itself, not per keyframe"
                ),
            ));
        }
        keyframes.push(LightKeyframe {
            time,
            fields: key.fields(),
            ease: key.ease.unwrap_or_default(),
        });
    }
    Ok(Some(LightSpec {
        fields: l.fields(),
        keyframes,
        volume: l.volume.map(|v| v.0),
        octaves: l.octaves.map(|v| v.0),
        turbulence_seed: l.turbulence.and_then(|t| t.seed),
    }))
}
